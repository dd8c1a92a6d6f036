about: a extends b extends a
base: empty
edit:
- file:
    a.yaml: |
      name: a
      extends: b.yaml
    b.yaml: |
      name: b
      extends: a.yaml
run: [models, show, '{dir}/a.yaml']
exit: 1
message: 'extends cycle: a extends b extends a'
