about: fit.optimiser instead of fit.optimizer
base: estimated
edit:
- config: {fit.optimiser: hom}
run: [fit, '{config}']
exit: 1
message: 'fit.optimiser: unknown key (did you mean ''optimizer''?)'
