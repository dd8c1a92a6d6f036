about: a unit the converter does not know
edit:
- config: {channels.seat_acc.units: m/s/s}
run: [estimate, '{config}']
exit: 1
message: 'channels.seat_acc.units: unknown unit ''m/s/s'''
