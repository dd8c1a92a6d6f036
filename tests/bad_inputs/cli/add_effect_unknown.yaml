about: --add-effect names no effect
base: estimated
run: [fit, '{config}', --add-effect, 'spring:at=m1']
exit: 1
message: unknown effect 'spring'
