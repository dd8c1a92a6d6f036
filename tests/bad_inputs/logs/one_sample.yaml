about: the plate log holds a single sample
edit:
- log: {file: s1_plate.csv, head: 1}
run: [estimate, '{config}']
exit: 1
message: only 1 sample
