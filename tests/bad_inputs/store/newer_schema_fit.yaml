about: fit into a store written by a newer seatfit
base: estimated
edit:
- store:
    attrs: {schema_version: 99}
run: [fit, '{config}']
exit: 1
message: written by a newer seatfit (schema 99
