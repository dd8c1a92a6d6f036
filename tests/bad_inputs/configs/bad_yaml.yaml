about: the config is not valid YAML
edit:
- file:
    study.yaml: |
      study: [unclosed
run: [estimate, '{config}']
exit: 1
message: not valid YAML at line
