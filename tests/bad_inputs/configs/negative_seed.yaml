about: a negative seed
base: estimated
edit:
- config: {fit.seed: -3}
run: [fit, '{config}']
exit: 1
message: 'fit.seed: must be >= 0'
