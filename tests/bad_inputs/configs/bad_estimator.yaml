about: an estimator that does not exist
edit:
- config: {estimate.estimator: H3}
run: [estimate, '{config}']
exit: 1
message: 'estimate.estimator: ''H3'' is not one of H1, H2'
