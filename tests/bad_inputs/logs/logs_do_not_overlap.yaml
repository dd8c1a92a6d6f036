about: the IMU log starts after the plate log ends
edit:
- log:
    file: s1_imu.csv
    time: {column: time, shift_from: 0, by: 100.0}
run: [estimate, '{config}']
exit: 1
message: s1_plate.csv:Ay, s1_imu.csv:torso_y do not overlap in time
