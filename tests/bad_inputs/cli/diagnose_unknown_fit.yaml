about: diagnose --fit of a fit the store lacks
base: fitted
run: [diagnose, '{config}', --fit, 042-x]
exit: 1
message: 'no fit ''042-x''; fits: 001-lateral-3dof-B-s1'
