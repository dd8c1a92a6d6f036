about: a parameter's bounds reversed in the model file
base: estimated
edit:
- file:
    bad.yaml: |
      name: bad
      direction: y
      coordinates: [y1]
      bodies: {m1: {mass: m, position: y1}}
      elements: [{type: spring_damper, between: [base, m1], k: k}]
      outputs: {am: {kind: apparent_mass}}
      parameters: {m: {value: 1, bounds: [2, 0], units: kg}, k: {value: 1, bounds: [0, 2], units: N/m}}
- config: {model.name: bad.yaml}
run: [fit, '{config}']
exit: 1
message: 'bad.yaml: parameters.m.bounds: needs low < high, got [2, 0]; give them in increasing order'
