about: --seed abc (click usage error)
base: estimated
run: [fit, '{config}', --seed, abc]
exit: 2
message: Invalid value for '--seed'
