about: a fit target that is no quantity
base: estimated
edit:
- config:
    fit.targets: [amm]
run: [fit, '{config}']
exit: 1
message: 'fit.targets[0]: ''amm'' names no quantity in estimate.quantities (did you mean ''am''?)'
