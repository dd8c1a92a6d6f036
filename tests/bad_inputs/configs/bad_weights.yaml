about: fit.weights inverse
base: estimated
edit:
- config: {fit.weights: inverse}
run: [fit, '{config}']
exit: 1
message: 'fit.weights: ''inverse'' is not one of none, random_error, inverse_variance'
