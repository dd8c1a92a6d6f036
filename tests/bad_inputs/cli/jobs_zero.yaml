about: --jobs 0 (click usage error)
base: estimated
run: [fit, '{config}', --jobs, '0']
exit: 2
message: Invalid value for '--jobs'
