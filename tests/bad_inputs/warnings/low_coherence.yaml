about: the torso channel is noise unrelated to the seat
edit:
- log:
    file: s1_plate.csv
    noise: {column: torso_1k, rms: 1.0, seed: 3}
run: [estimate, '{config}']
exit: 0
warning: 'session ''s1'', quantity ''torso_single_rate'': coherence below 0.5'
flag: {group: spectra/s1/torso_single_rate, attr: warnings, contains: coherence below 0.5}
