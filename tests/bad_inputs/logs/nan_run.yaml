about: 30 NaN in a row in the seat acceleration
edit:
- log:
    file: s1_plate.csv
    set:
      column: Ay
      rows: [10, 40]
      value: nan
run: [estimate, '{config}']
exit: 1
message: column 'Ay' has 30 missing, NaN or infinite values at lines 12-41
