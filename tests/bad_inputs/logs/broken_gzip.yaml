about: a .csv.gz log that is not gzip
edit:
- file:
    s1_plate.csv.gz: |
      not gzip at all
- config: {sessions.0.logs.plate.path: s1_plate.csv.gz}
run: [estimate, '{config}']
exit: 1
message: 's1_plate.csv.gz: cannot be read as CSV: Not a gzipped file'
