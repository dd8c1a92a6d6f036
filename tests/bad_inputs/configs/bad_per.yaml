about: fit.per subject
base: estimated
edit:
- config: {fit.per: subject}
run: [fit, '{config}']
exit: 1
message: 'fit.per: ''subject'' is not one of session, mean, joint'
