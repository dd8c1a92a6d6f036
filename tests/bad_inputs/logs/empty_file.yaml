about: the plate log is an empty file
edit:
- file: {s1_plate.csv: ''}
run: [estimate, '{config}']
exit: 1
message: the file is empty
