about: two time stamps swapped
edit:
- log:
    file: s1_plate.csv
    time: {column: t_s, swap: 200}
run: [estimate, '{config}']
exit: 1
message: time column 't_s' is decreasing at line 203
