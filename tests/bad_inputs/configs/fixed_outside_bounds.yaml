about: a fixed value outside the parameter's bounds
base: estimated
edit:
- config:
    model.fixed: {k1: 1000000000.0}
run: [fit, '{config}']
exit: 1
message: outside its bounds
