about: '''seatfit run'' of a config whose fit names no optimizer: no store'
base: estimated
edit:
- remove: [results]
- config: {fit.optimizer: hom2}
run: [run, '{config}']
exit: 1
message: unknown optimizer 'hom2'
