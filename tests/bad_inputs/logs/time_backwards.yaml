about: the whole time column runs backwards
edit:
- log:
    file: s1_plate.csv
    time: {column: t_s, reverse: true}
run: [estimate, '{config}']
exit: 1
message: time column 't_s' is decreasing at line 3
