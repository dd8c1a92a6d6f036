about: the config declares fs 500 Hz, the time column says 1 kHz
edit:
- config: {sessions.0.logs.plate.fs: 500.0}
run: [estimate, '{config}']
exit: 1
message: 'gives 1000 Hz but the config declares fs: 500 Hz'
