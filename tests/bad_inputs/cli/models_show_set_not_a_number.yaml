about: models show --set k1=abc (click usage error)
base: empty
run: [models, show, lateral-3dof-B, --set, k1=abc]
exit: 2
message: '''abc'' is not a number'
