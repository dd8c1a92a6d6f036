about: a seed of 1.5
base: estimated
edit:
- config: {fit.seed: 1.5}
run: [fit, '{config}']
exit: 1
message: 'fit.seed: must be a whole number'
