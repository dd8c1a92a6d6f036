about: simulate --set of a parameter the model lacks
base: empty
run: [simulate, lateral-3dof-B, --out, '{dir}/sim', --set, k9=3]
exit: 1
message: unknown parameters ['k9']
