about: simulate --subjects 0
base: empty
run: [simulate, lateral-3dof-B, --out, '{dir}/sim', --subjects, '0']
exit: 1
message: '--subjects 0: need at least 1'
