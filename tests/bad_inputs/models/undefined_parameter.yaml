about: an element stiffness that no parameter defines
base: estimated
edit:
- file:
    bad.yaml: |
      name: bad
      direction: y
      coordinates: [y1]
      bodies: {m1: {mass: m, position: y1}}
      elements: [{type: spring_damper, between: [base, m1], k: kx}]
      outputs: {am: {kind: apparent_mass}}
      parameters: {m: {value: 1, bounds: [0, 2], units: kg}, k: {value: 1, bounds: [0, 2], units: N/m}}
- config: {model.name: bad.yaml}
run: [fit, '{config}']
exit: 1
message: 'bad.yaml: elements[0].k: undefined parameter ''kx'''
