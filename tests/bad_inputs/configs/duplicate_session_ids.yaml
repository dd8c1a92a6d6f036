about: two sessions with one id
edit:
- config:
    sessions.1:
      id: s1
      subject: p2
      magnitude: 2.0
      logs:
        plate: {path: s1_plate.csv, time: t_s}
        imu: {path: s1_imu.csv, time: time}
run: [estimate, '{config}']
exit: 1
message: 'sessions[s1]: duplicated session id'
