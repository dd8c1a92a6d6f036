about: a transmissibility target matching several outputs
base: estimated
edit:
- config:
    fit.targets: [torso]
run: [fit, '{config}']
exit: 1
message: '''torso'' (transmissibility) matches several outputs'
