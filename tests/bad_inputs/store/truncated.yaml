about: a store cut short (a copy that stopped half-way)
base: estimated
edit:
- store: {truncate: 4096}
run: [fit, '{config}']
exit: 1
message: cannot be opened as HDF5
