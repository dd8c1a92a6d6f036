about: model.nme instead of model.name
base: estimated
edit:
- config: {model.nme: x}
run: [fit, '{config}']
exit: 1
message: 'model.nme: unknown key (did you mean ''name''?)'
