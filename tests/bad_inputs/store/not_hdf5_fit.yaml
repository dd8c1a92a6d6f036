about: the config's store is a text file
base: estimated
edit:
- remove: [results/store.h5]
- file:
    results/store.h5: |
      not hdf5
run: [fit, '{config}']
exit: 1
message: not an HDF5 results store
