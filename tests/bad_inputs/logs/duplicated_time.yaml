about: one time stamp repeated
edit:
- log:
    file: s1_plate.csv
    time: {column: t_s, duplicate: 100}
run: [estimate, '{config}']
exit: 1
message: time column 't_s' is duplicated at line 102
