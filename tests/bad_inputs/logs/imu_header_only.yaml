about: the IMU log has no data rows
edit:
- file:
    s1_imu.csv: |
      time,torso_y
run: [estimate, '{config}']
exit: 1
message: has a header but no data rows
