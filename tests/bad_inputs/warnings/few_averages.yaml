about: '16 s segments of a 40 s record: 4 averages'
edit:
- config: {estimate.segment_s: 16.0}
run: [estimate, '{config}']
exit: 0
warning: 'session ''s1'', quantity ''am'': only 4 averages'
flag: {group: spectra/s1/am, attr: warnings, contains: only 4 averages}
