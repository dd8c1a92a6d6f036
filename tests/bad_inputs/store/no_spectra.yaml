about: a store without /spectra
base: estimated
edit:
- store:
    del_groups: [spectra]
run: [fit, '{config}']
exit: 1
message: has no spectra; run 'seatfit estimate' first
