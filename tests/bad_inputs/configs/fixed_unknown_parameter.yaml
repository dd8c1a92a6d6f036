about: model.fixed names a parameter the model lacks
base: estimated
edit:
- config:
    model.fixed: {k_1: 10000.0}
run: [fit, '{config}']
exit: 1
message: k_1
