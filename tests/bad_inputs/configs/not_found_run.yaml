about: '''seatfit run'' on a config path that does not exist'
run: [run, '{dir}/nope.yaml']
exit: 1
message: config file not found
