about: '''seatfit fit'' without a config (click usage error)'
run: [fit]
exit: 2
message: Missing argument 'CONFIG'
