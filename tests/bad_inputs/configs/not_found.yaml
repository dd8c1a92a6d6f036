about: the config path does not exist
run: [estimate, '{dir}/nope.yaml']
exit: 1
message: config file not found
