about: a model that extends itself
base: estimated
edit:
- file:
    bad.yaml: |
      name: bad
      extends: bad.yaml
- config: {model.name: bad.yaml}
run: [fit, '{config}']
exit: 1
message: 'extends cycle: bad extends bad'
