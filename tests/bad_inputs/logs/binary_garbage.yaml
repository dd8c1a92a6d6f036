about: the plate log is binary junk
edit:
- file:
    s1_plate.csv: "\0\x01\x02PK\x03\x04\0\0junk\n\0\0"
run: [estimate, '{config}']
exit: 1
message: 's1_plate.csv: no column ''t_s'''
