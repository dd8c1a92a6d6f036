about: the seat accelerometer sits at its rail for 10 % of the record
edit:
- log:
    file: s1_plate.csv
    clip_quantile: {column: Ay, q: 0.9}
run: [estimate, '{config}']
exit: 0
warning: 'session ''s1'', quantity ''am'': channel ''seat_acc'' looks clipped'
flag: {group: spectra/s1/am, attr: warnings, contains: looks clipped}
