about: a channel names a column the log does not have
edit:
- config: {channels.seat_force.column: Fz}
run: [estimate, '{config}']
exit: 1
message: no column 'Fz'
