about: diagnose a store that holds no fits
base: estimated
run: [diagnose, '{config}']
exit: 1
message: has no fits; run 'seatfit fit' first
