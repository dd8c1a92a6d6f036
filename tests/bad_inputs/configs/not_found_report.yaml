about: '''seatfit report'' on a config path that does not exist'
run: [report, '{dir}/nope.yaml']
exit: 1
message: config file not found
