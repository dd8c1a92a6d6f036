about: the plate log holds two samples
edit:
- log: {file: s1_plate.csv, head: 2}
run: [estimate, '{config}']
exit: 1
message: the record is 0.00 s at 1000 Hz, too short for segments of 8.00 s
