about: both segment_s and averages are given
edit:
- config: {estimate.averages: 19}
run: [estimate, '{config}']
exit: 1
message: give either segment_s
