about: a clock time in the time column
edit:
- log:
    file: s1_plate.csv
    set: {column: t_s, rows: 300, value: '12:00:01'}
run: [estimate, '{config}']
exit: 1
message: column 't_s' has a non-numeric value '12:00:01' at line 302
