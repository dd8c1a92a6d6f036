about: a missing column, a store already there
base: estimated
edit:
- config: {channels.seat_force.column: Fz}
run: [estimate, '{config}']
exit: 1
message: no column 'Fz'
