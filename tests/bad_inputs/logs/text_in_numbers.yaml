about: a word in the force column
edit:
- log:
    file: s1_plate.csv
    set: {column: Fy, rows: 57, value: abc}
run: [estimate, '{config}']
exit: 1
message: column 'Fy' has a non-numeric value 'abc' at line 59
