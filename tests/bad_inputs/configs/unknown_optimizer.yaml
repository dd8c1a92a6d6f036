about: an optimizer that does not exist
base: estimated
edit:
- config: {fit.optimizer: hom2}
run: [fit, '{config}']
exit: 1
message: unknown optimizer 'hom2'
