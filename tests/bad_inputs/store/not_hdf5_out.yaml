about: estimate --out to a file that is not HDF5
edit:
- file: {bogus.h5: not hdf5}
run: [estimate, '{config}', --out, '{dir}/bogus.h5']
exit: 1
message: not an HDF5 results store
