about: a model file that is not valid YAML
base: estimated
edit:
- file:
    bad.yaml: |
      name: bad
      bodies: {m1: [
- config: {model.name: bad.yaml}
run: [fit, '{config}']
exit: 1
message: invalid YAML at line
