about: --model names no model
base: estimated
run: [fit, '{config}', --model, lateral-9dof]
exit: 1
message: unknown model 'lateral-9dof'
