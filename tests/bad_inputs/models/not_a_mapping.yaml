about: a model file holding a list
base: estimated
edit:
- file:
    bad.yaml: |
      - name
      - bodies
- config: {model.name: bad.yaml}
run: [fit, '{config}']
exit: 1
message: a model file must hold a mapping
