about: a polish method the Complex optimiser does not have
base: estimated
edit:
- config:
    fit.optimizer: complex
    fit.options: {polish: bfgs}
run: [fit, '{config}']
exit: 1
message: polish
