about: a missing time stamp
edit:
- log:
    file: s1_plate.csv
    set: {column: t_s, rows: 300, value: nan}
run: [estimate, '{config}']
exit: 1
message: column 't_s' has 1 missing, NaN or infinite values at line 302
