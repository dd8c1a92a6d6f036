about: --add-effect without NAME:key=value
base: estimated
run: [fit, '{config}', --add-effect, 'attached_mass:base']
exit: 1
message: expected NAME:key=value
