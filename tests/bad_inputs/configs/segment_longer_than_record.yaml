about: 100 s segments for a 40 s record
edit:
- config: {estimate.segment_s: 100.0}
run: [estimate, '{config}']
exit: 1
message: too short for segments of
