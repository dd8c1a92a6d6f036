about: '''models show'' of a name that is not in the catalog'
base: empty
run: [models, show, lateral-3dof-Q]
exit: 1
message: unknown model 'lateral-3dof-Q'
