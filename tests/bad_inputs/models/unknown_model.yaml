about: model.name is no catalog name, alias or file
base: estimated
edit:
- config: {model.name: lateral-3dof-Q}
run: [fit, '{config}']
exit: 1
message: unknown model 'lateral-3dof-Q'
