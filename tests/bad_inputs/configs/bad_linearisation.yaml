about: model.linearisation misspelt
base: estimated
edit:
- config: {model.linearisation: envelop}
run: [fit, '{config}']
exit: 1
message: 'model.linearisation: ''envelop'' is not one of gaussian, envelope (did you mean ''envelope''?)'
