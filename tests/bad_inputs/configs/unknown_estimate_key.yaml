about: a misspelt estimate key
edit:
- config: {estimate.windw: hann}
run: [estimate, '{config}']
exit: 1
message: 'estimate.windw: unknown key'
