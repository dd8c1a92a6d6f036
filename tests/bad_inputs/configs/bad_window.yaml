about: a window scipy calls hann but the config calls hanning
edit:
- config: {estimate.window: hanning}
run: [estimate, '{config}']
exit: 1
message: 'estimate.window: ''hanning'' is not one of'
