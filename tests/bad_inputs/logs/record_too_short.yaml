about: 2 s of plate data for 8 s segments
edit:
- log: {file: s1_plate.csv, head: 2000}
run: [estimate, '{config}']
exit: 1
message: the record is 2.00 s at 1000 Hz, too short for segments of 8.00 s
