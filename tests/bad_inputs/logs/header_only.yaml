about: the plate log has its header and no data rows
edit:
- file:
    s1_plate.csv: |
      t_s,Ay,Fy,torso_1k
run: [estimate, '{config}']
exit: 1
message: has a header but no data rows
