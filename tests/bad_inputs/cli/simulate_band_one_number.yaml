about: simulate --band with one number
base: empty
run: [simulate, lateral-3dof-B, --out, '{dir}/sim', --band, '5']
exit: 1
message: expected 2 comma-separated numbers
