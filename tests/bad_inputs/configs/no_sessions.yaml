about: an empty session list
edit:
- config:
    sessions: []
run: [estimate, '{config}']
exit: 1
message: 'sessions: must be a non-empty list of sessions'
