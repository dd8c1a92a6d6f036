about: model.bounds with low > high
base: estimated
edit:
- config:
    model.bounds:
      k1: [50000.0, 1000.0]
run: [fit, '{config}']
exit: 1
message: 'model.bounds.k1: needs low < high'
