about: an initial value outside the parameter's bounds
base: estimated
edit:
- config:
    model.initial: {k1: 5000000.0}
run: [fit, '{config}']
exit: 1
message: outside its bounds
