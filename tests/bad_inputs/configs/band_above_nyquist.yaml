about: the band reaches above the IMU's Nyquist frequency
edit:
- config:
    estimate.band_hz: [0.5, 80.0]
run: [estimate, '{config}']
exit: 1
message: upper limit 80 Hz is above the Nyquist frequency 64 Hz
