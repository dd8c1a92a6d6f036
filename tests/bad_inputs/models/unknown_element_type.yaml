about: an element type that does not exist
base: estimated
edit:
- file:
    bad.yaml: |
      name: bad
      direction: y
      coordinates: [y1]
      bodies: {m1: {mass: m, position: y1}}
      elements: [{type: spring, between: [base, m1], k: k}]
      outputs: {am: {kind: apparent_mass}}
      parameters: {m: {value: 1, bounds: [0, 2], units: kg}, k: {value: 1, bounds: [0, 2], units: N/m}}
- config: {model.name: bad.yaml}
run: [fit, '{config}']
exit: 1
message: 'elements[0].type: unknown element type ''spring'''
