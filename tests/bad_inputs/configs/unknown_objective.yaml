about: an objective that does not exist
base: estimated
edit:
- config: {fit.objective: qe}
run: [fit, '{config}']
exit: 1
message: unknown objective 'qe'
