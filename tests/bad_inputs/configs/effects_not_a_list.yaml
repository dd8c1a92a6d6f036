about: model.effects is a string
base: estimated
edit:
- config: {model.effects: link}
run: [fit, '{config}']
exit: 1
message: 'model.effects: must be a list of mappings'
