about: '''seatfit run'' with an initial value outside its bounds, a store there'
base: estimated
edit:
- config:
    model.initial: {k1: 5000000.0}
run: [run, '{config}']
exit: 1
message: outside its bounds
