about: one infinite seat acceleration
edit:
- log:
    file: s1_plate.csv
    set: {column: Ay, rows: 5, value: inf}
run: [estimate, '{config}']
exit: 1
message: infinite values at line 7
