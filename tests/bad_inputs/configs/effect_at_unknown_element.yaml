about: softening at an element the model lacks
base: estimated
edit:
- config:
    model.effects:
    - {effect: softening, at: k9}
run: [fit, '{config}']
exit: 1
message: 'model.effects[0]: effect softening: at=''k9'' is not an element of lateral-3dof-B'
