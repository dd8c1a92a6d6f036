about: report a store that holds no fits
base: estimated
run: [report, '{config}']
exit: 1
message: has no fits; run 'seatfit fit' first
