about: '''models show --set'' of a parameter the model lacks'
base: empty
run: [models, show, lateral-3dof-B, --set, k9=1]
exit: 1
message: 'lateral-3dof-B.yaml: unknown parameters [''k9'']'
