# Nonlinear variant of vertical-8dof-localised. Source: Liu & Qiu (2020) section 4.5, eq. (2),
# Table 4. Quadratic softening springs on the six seat-interface springs and the viscera:
#
#   f_s(z) = k0 z - kn z |z|                                            (eq. 2)
#
# (the extraction lost eq. 2's minus sign; "softening" fixes it), each element's force
# k0 d - kn d|d| + c d' with d its stretch. k0 and kn from Table 4 (k0 = the linear model's
# values at 0.25 m/s^2 rms; kn chosen by the study to match 0.5 and 1.0 m/s^2). All other
# parameters "the same as in the linear model with vibration 0.25 m/s^2": the study's
# fitted 0.25 m/s^2 values are not printed, so the parent's (Table 2) are used.
#
# Evaluation: in the time domain by seatfit.simulate (the study: RK4, random 0.25-30 Hz,
# 60 s, CSD method eq. 3 at 0.25 Hz); in the frequency domain by statistical
# linearisation at a given input PSD (seatfit.models.nonlinear.equivalent_parameters,
# k_eq = k0 - 2 sqrt(2/pi) kn sigma_d iterated with sigma_d from the linearised model),
# or, with model.linearisation: envelope, by the describing-function stiffness averaged
# over the response envelope (envelope_sets), which the fit uses for every session's own
# input spectrum. The FRFs of this model as such (LinearModel.frf) are at zero amplitude
# (k = k0). The stretch_* outputs are the elements' deflections per base acceleration
# (kind deflection), needed for sigma_d.
name: vertical-8dof-localised-nl
aliases: [8dof-nl]
description: vertical-8dof-localised with quadratic softening (eq. 2, Table 4) on the six seat-interface springs and the viscera
source: Liu & Qiu (2020) MSSP 135 106394, section 4.5, eq. (2), Table 4
extends: vertical-8dof-localised
elements:   # replace the parent's elements of the same key (the stiffness name), adding kn
  - {type: spring_damper, between: [base, IT], direction: [0, 1], k: ktz, c: ctz, kn: kn_ktz}
  - {type: spring_damper, between: [base, MT], direction: [0, 1], k: kmz, c: cmz, kn: kn_kmz}
  - {type: spring_damper, between: [base, FT], direction: [0, 1], k: kfz, c: cfz, kn: kn_kfz}
  - {type: spring_damper, between: [base, IT], direction: [1, 0], k: ktx, c: ctx, kn: kn_ktx}
  - {type: spring_damper, between: [base, MT], direction: [1, 0], k: kmx, c: cmx, kn: kn_kmx}
  - {type: spring_damper, between: [base, FT], direction: [1, 0], k: kfx, c: cfx, kn: kn_kfx}
  - {type: spring_damper, between: [V0, viscera], direction: [cos(a10), sin(a10)], k: kv, c: cv, kn: kn_kv}
outputs:
  stretch_ktz: {kind: deflection, across: ktz}
  stretch_kmz: {kind: deflection, across: kmz}
  stretch_kfz: {kind: deflection, across: kfz}
  stretch_ktx: {kind: deflection, across: ktx}
  stretch_kmx: {kind: deflection, across: kmx}
  stretch_kfx: {kind: deflection, across: kfx}
  stretch_kv:  {kind: deflection, across: kv}
parameters:
  # Table 4 k0 (bounds half / double of k0) and kn (bounds 0 .. 4 kn)
  ktz: {value: 86423, bounds: [43211.5, 172846], units: N/m, description: "vertical stiffness, ischial tuberosities (Table 4 k0)"}
  kmz: {value: 18873, bounds: [9436.5, 37746], units: N/m, description: "vertical stiffness, mid thighs (Table 4 k0)"}
  kfz: {value: 64537, bounds: [32268.5, 129074], units: N/m, description: "vertical stiffness, front thighs (Table 4 k0)"}
  ktx: {value: 23217, bounds: [11608.5, 46434], units: N/m, description: "fore-aft stiffness, ischial tuberosities (Table 4 k0)"}
  kmx: {value: 18328, bounds: [9164, 36656], units: N/m, description: "fore-aft stiffness, mid thighs (Table 4 k0)"}
  kfx: {value: 20052, bounds: [10026, 40104], units: N/m, description: "fore-aft stiffness, front thighs (Table 4 k0)"}
  kv:  {value: 27216, bounds: [13608, 54432], units: N/m, description: "viscera stiffness (Table 4 k0)"}
  kn_ktz: {value: 5.18e7, bounds: [0, 2.072e8], units: N/m^2, description: "quadratic softening, ischial vertical (Table 4)"}
  kn_kmz: {value: 5.66e6, bounds: [0, 2.264e7], units: N/m^2, description: "quadratic softening, mid-thigh vertical"}
  kn_kfz: {value: 3.87e7, bounds: [0, 1.548e8], units: N/m^2, description: "quadratic softening, front-thigh vertical"}
  kn_ktx: {value: 6.97e6, bounds: [0, 2.788e7], units: N/m^2, description: "quadratic softening, ischial fore-aft"}
  kn_kmx: {value: 1.10e7, bounds: [0, 4.4e7], units: N/m^2, description: "quadratic softening, mid-thigh fore-aft"}
  kn_kfx: {value: 1.20e7, bounds: [0, 4.8e7], units: N/m^2, description: "quadratic softening, front-thigh fore-aft"}
  kn_kv:  {value: 1.63e7, bounds: [0, 6.52e7], units: N/m^2, description: "quadratic softening, viscera"}
