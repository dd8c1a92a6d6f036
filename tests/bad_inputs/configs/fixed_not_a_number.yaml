about: model.fixed value is a word
base: estimated
edit:
- config:
    model.fixed: {k1: stiff}
run: [fit, '{config}']
exit: 1
message: 'model.fixed.k1: must be a number'
