about: a log path that does not exist
edit:
- config: {sessions.0.logs.plate.path: nowhere.csv}
run: [estimate, '{config}']
exit: 1
message: 'nowhere.csv: log file not found'
