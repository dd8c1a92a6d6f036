about: 'fit before estimate: no store'
base: estimated
edit:
- remove: [results]
run: [fit, '{config}']
exit: 1
message: no results store there; run 'seatfit estimate' first
