about: a quantity names an undefined channel
edit:
- config: {estimate.quantities.1.output: head_acc}
run: [estimate, '{config}']
exit: 1
message: channel 'head_acc' is not defined
