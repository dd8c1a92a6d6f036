about: the clock jumps by 0.4 ms from row 500 on
edit:
- log:
    file: s1_plate.csv
    time: {column: t_s, shift_from: 500, by: 0.0004}
run: [estimate, '{config}']
exit: 1
message: 'set ''resample: true'' for log ''plate'''
