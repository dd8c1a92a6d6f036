# The localised apparent-mass study of Liu & Qiu (2020), MSSP 135, 106394 (seed
# localised-apparent-mass-nonlinearity-liu-qiu.txt): a subject on a rigid seat, upright,
# no backrest, feet unsupported; vertical random vibration 0.2-20 Hz at 0.25, 0.5 and
# 1.0 m/s^2 rms, 60 s each; vertical and fore-aft forces measured by three force plates
# under the ischial tuberosities, the mid thighs and the front thighs (section 2.2,
# Table 1). Eight quantities per session (Table 1): overall and localised vertical in-line
# apparent masses (force z / seat acceleration z) and fore-aft cross-axis apparent masses
# (force x / seat acceleration z), all at 0.25 Hz resolution (section 2.2: 0.25-15 Hz at
# 0.25 Hz for the vertical ones, 1.5-15 Hz for the cross-axis ones, whose coherence is
# low below 1.5 Hz): each quantity carries its own band_hz.
#
# Fit: eq. (1) (objective modphase: modulus and phase, W_m = 1, W_p = mean |M|^2 by
# default, summed over the eight quantities inside one root) by seatfit's default
# multistart over the hard limits below (model.bounds: 1/8 and 8 times Table 2's
# initial values, the region Liu & Qiu's re-centring can reach in three doublings).
# The study's own method, Box's Complex with the bound handling of Fig. 2 (first
# boundaries half and double of Table 2, a parameter ending on a boundary re-centred,
# at most three rounds), is `optimizer: complex` with
# `options: {bounds: start, max_recentre: 3, maxiter: 500, polish: gradient}`. One fit per session
# (per subject and magnitude, as the study).
#
# Data: ../sample_data/localised/data/, written by sample_data/make_localised_data.py
# (see sample_data/README.md): a synthetic subject at the three magnitudes, random
# vertical seat vibration 0.25-30 Hz, 60 s at 200 Hz; one log per run with the seat
# acceleration, the vertical and fore-aft forces of the three plates and their sums
# (columns below). The plates' top-plate inertia is already cancelled in the logs
# (plate_mass_kg 0): the cross-axis quantities must not have a vertical plate inertia
# subtracted.
study: vertical-8dof-localised
output: ../results/vertical-8dof-localised.h5
sessions:
  - id: s01-e1
    subject: s01
    magnitude: 0.25           # unweighted rms vertical seat acceleration, m/s^2
    logs:
      plate: {path: ../sample_data/localised/data/s01-e1_plates.csv.gz, time: t_s}
  - id: s01-e2
    subject: s01
    magnitude: 0.5
    logs:
      plate: {path: ../sample_data/localised/data/s01-e2_plates.csv.gz, time: t_s}
  - id: s01-e3
    subject: s01
    magnitude: 1.0
    logs:
      plate: {path: ../sample_data/localised/data/s01-e3_plates.csv.gz, time: t_s}
channels:
  seat_acc:  {log: plate, column: Az_seat, units: m/s^2}
  Fz_total:  {log: plate, column: Fz_total, units: N}     # sum of the three plates
  Fx_total:  {log: plate, column: Fx_total, units: N}
  Fz_it:     {log: plate, column: Fz_it, units: N}        # ischial tuberosities
  Fz_mid:    {log: plate, column: Fz_mid, units: N}       # mid thighs
  Fz_front:  {log: plate, column: Fz_front, units: N}     # front thighs
  Fx_it:     {log: plate, column: Fx_it, units: N}
  Fx_mid:    {log: plate, column: Fx_mid, units: N}
  Fx_front:  {log: plate, column: Fx_front, units: N}
estimate:
  window: hann
  segment_s: 4.0              # 0.25 Hz resolution (section 2.2, eq. 3)
  overlap: 0.5
  estimator: H1               # CSD method, eq. (3): S_af / S_aa
  detrend: constant
  band_hz: [0.25, 15.0]
  quantities:                 # names = the model's outputs (B.26-B.31, Table 1)
    - {name: AMzz,  kind: apparent_mass, force: Fz_total, acceleration: seat_acc, plate_mass_kg: 0.0}
    - {name: AMzzt, kind: apparent_mass, force: Fz_it,    acceleration: seat_acc, plate_mass_kg: 0.0}
    - {name: AMzzm, kind: apparent_mass, force: Fz_mid,   acceleration: seat_acc, plate_mass_kg: 0.0}
    - {name: AMzzf, kind: apparent_mass, force: Fz_front, acceleration: seat_acc, plate_mass_kg: 0.0}
    - {name: AMzx,  kind: apparent_mass, force: Fx_total, acceleration: seat_acc, plate_mass_kg: 0.0, band_hz: [1.5, 15.0]}
    - {name: AMzxt, kind: apparent_mass, force: Fx_it,    acceleration: seat_acc, plate_mass_kg: 0.0, band_hz: [1.5, 15.0]}
    - {name: AMzxm, kind: apparent_mass, force: Fx_mid,   acceleration: seat_acc, plate_mass_kg: 0.0, band_hz: [1.5, 15.0]}
    - {name: AMzxf, kind: apparent_mass, force: Fx_front, acceleration: seat_acc, plate_mass_kg: 0.0, band_hz: [1.5, 15.0]}
model:
  name: 8dof                  # vertical-8dof-localised
  fixed: {}
  bounds:                     # hard limits for the re-centring: Table 2 / 8 .. x 8
    ktz: [15678, 1003392]
    kmz: [1716.75, 109872]
    kfz: [1716.75, 109872]
    kv: [3425, 219200]
    ktx: [1387.5, 88800]
    kmx: [1387.5, 88800]
    kfx: [1387.5, 88800]
    ctz: [126.25, 8080]
    cmz: [10, 640]
    cfz: [10, 640]
    cv: [24.375, 1560]
    ctx: [82.375, 5272]
    cmx: [5.625, 360]
    cfx: [5.625, 360]
    kjt: [59.625, 3816]
    kj1: [59.625, 3816]
    kj2: [130, 8320]
    kj3: [151.25, 9680]
    kj4: [1.25, 80]
    cjt: [0.84, 53.76]
    cj1: [0.84, 53.76]
    cj2: [6.8, 435.2]
    cj3: [1.02125, 65.36]
    cj4: [0.625, 40]
fit:
  targets: [AMzz, AMzzt, AMzzm, AMzzf, AMzx, AMzxt, AMzxm, AMzxf]
  objective: modphase         # eq. (1)
  weights: none
  optimizer: multistart
  # Sample s01-e1: 12.87 (11 of 17 starts), the value Box's method finished by the
  # gradient method reaches; about 10 s a session against its 6 s (Box's method alone:
  # about 100 s and 13.06).
  seed: 1
  per: session
report: {formats: [md, html]}
