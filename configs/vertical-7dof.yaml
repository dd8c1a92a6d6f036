# The 7-DOF vertical transmissibility study (seed 7dof-vertical-transmissibility-hom.txt):
# one seated subject on a viscoelastic vehicle seat, vertical random vibration at 0.5 and
# 2.0 m/s^2 rms, 5 min per session; IMUs (128 Hz) at the head, chest, thigh, leg and the
# seat base (section 3.1, Fig. 5b). Transmissibility base -> segment with a Hann window,
# 50 % overlap and 19 averages (section 3.1), fitted in 0-15 Hz with the normalised integral
# error (eq. 25) by HOM (section 4.4), the 7-DOF model with the bounds of eq. (25).
# Data: ../sample_data/vertical/data/ (synthetic, `seatfit simulate`; see sample_data/README.md:
# 65 s per run, excitation 0.5-30 Hz, so the band starts at 0.5 Hz).
#
# Fits: one per vibration magnitude (per: mean groups the sessions by magnitude; with one
# session per magnitude it is that session), all four segments jointly. The study also fits
# each segment's transmissibility alone and compares the parameters: run
#   seatfit fit configs/vertical-7dof.yaml            (joint, this file)
# and, until the config can hold several target sets, a copy of this file with
# fit.targets: [head] (then [trunk], [thigh], [leg]).
# Sensitivity (eq. 27, Table 9) of a stored fit:
#   seatfit sensitivity configs/vertical-7dof.yaml --fit 001-vertical-7dof-mean-0.5
study: vertical-7dof
output: ../results/vertical-7dof.h5
sessions:
  - id: s01-e1
    subject: s01
    magnitude: 0.5            # unweighted rms base acceleration, m/s^2
    logs:
      imu: {path: ../sample_data/vertical/data/s01-e1_imu.csv.gz, time: time}
  - id: s01-e2
    subject: s01
    magnitude: 2.0
    logs:
      imu: {path: ../sample_data/vertical/data/s01-e2_imu.csv.gz, time: time}
channels:                     # vertical (z) axes of the five IMUs, in g
  seat_acc:  {log: imu, column: seat_z, units: g}
  head_acc:  {log: imu, column: head_z, units: g}
  chest_acc: {log: imu, column: trunk_z, units: g}   # the chest IMU
  thigh_acc: {log: imu, column: thigh_z, units: g}
  leg_acc:   {log: imu, column: leg_z, units: g}
estimate:
  window: hann
  averages: 19                # 19 segments with 50 % overlap over the record (MATLAB modalfrf)
  overlap: 0.5
  estimator: H1
  detrend: constant
  band_hz: [0.5, 15.0]        # the study's 0-15 Hz, from where the sample data are excited
  quantities:
    - {name: head, kind: transmissibility, input: seat_acc, output: head_acc}
    - {name: trunk, kind: transmissibility, input: seat_acc, output: chest_acc}
    - {name: thigh, kind: transmissibility, input: seat_acc, output: thigh_acc}
    - {name: leg, kind: transmissibility, input: seat_acc, output: leg_acc}
model:
  name: 7dof                  # vertical-7dof; outputs head, trunk (chest IMU), thigh, leg
  fixed: {}                   # e.g. move a sensor: {s_chest: 0.45}
  bounds: {}                  # eq. (25)'s bounds are the model's
fit:
  target_sets:                # all four segments jointly, then each segment alone
    - [head, trunk, thigh, leg]  # (each maps to the model output of the same name)
    - [head]
    - [trunk]
    - [thigh]
    - [leg]
  objective: nie              # eq. (25)
  objective_options: {mode: modulus}     # IMU transmissibility fitted as modulus (NOTES.md)
  weights: none
  optimizer: multistart       # the default; the study's HOM (GA 180 / 18 / 0.85 -> gradient -> mGA
                              # rounds) is `--optimizer hom`
  seed: 1
  per: mean                   # one fit per magnitude
report: {formats: [md, html]}
