about: pop_sise for pop_size
base: estimated
edit:
- config:
    fit.optimizer: ga
    fit.options: {pop_sise: 50}
run: [fit, '{config}']
exit: 1
message: unknown option 'pop_sise'
