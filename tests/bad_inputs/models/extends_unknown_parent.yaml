about: extends names no model
base: estimated
edit:
- file:
    bad.yaml: |
      name: bad
      extends: nowhere.yaml
- config: {model.name: bad.yaml}
run: [fit, '{config}']
exit: 1
message: 'bad.yaml: extends: unknown model ''nowhere.yaml'''
