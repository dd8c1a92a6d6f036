about: an HDF5 file without the study attribute
base: estimated
edit:
- store:
    del_attrs: [study]
run: [estimate, '{config}']
exit: 1
message: an HDF5 file but not a seatfit store
