about: the band's limits are swapped
edit:
- config:
    estimate.band_hz: [15, 0.5]
run: [estimate, '{config}']
exit: 1
message: 'estimate.band_hz: needs low < high'
