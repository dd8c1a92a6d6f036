about: sensitivity --fit of a fit the store lacks
base: fitted
run: [sensitivity, '{config}', --fit, 042-x]
exit: 1
message: has no fit '042-x'
