about: --optimizer names no optimizer
base: estimated
run: [fit, '{config}', --optimizer, newton]
exit: 1
message: unknown optimizer 'newton'
