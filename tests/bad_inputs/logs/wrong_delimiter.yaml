about: the plate log is ';'-delimited
edit:
- log: {file: s1_plate.csv, delimiter: ;}
run: [estimate, '{config}']
exit: 1
message: the header looks ';'-delimited
