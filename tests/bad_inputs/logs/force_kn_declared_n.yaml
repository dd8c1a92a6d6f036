about: the force log is in kN, the config says N
edit:
- log:
    file: s1_plate.csv
    scale: {column: Fy, factor: 0.001}
run: [estimate, '{config}']
exit: 1
message: check the units of channel 'seat_force' (kN declared as N?)
