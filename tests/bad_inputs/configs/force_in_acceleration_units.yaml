about: the force channel declared in g
edit:
- config: {channels.seat_force.units: g}
run: [estimate, '{config}']
exit: 1
message: a apparent_mass force must be convertible to N
