about: the config is a YAML list
edit:
- file:
    study.yaml: |
      - study
      - output
run: [estimate, '{config}']
exit: 1
message: the config must be a YAML mapping
