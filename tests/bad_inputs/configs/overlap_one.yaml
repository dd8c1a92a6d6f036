about: overlap of 1 (segments never advance)
edit:
- config: {estimate.overlap: 1.0}
run: [estimate, '{config}']
exit: 1
message: 'estimate.overlap: must be in [0, 1)'
