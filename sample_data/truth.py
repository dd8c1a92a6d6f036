"""The truth behind sample_data/lateral and sample_data/vertical (tests import this).

Kept out of sample_data/README.md on purpose: the README describes the recordings as a
laboratory would; what the data hides is for the tests (and for a user who wants to
check what ``seatfit diagnose`` found).

lateral/ : model ``lateral-3dof-B`` (catalog defaults, Table 3 model B, e1) plus one
hidden effect, an ``attached_mass`` joined to the base: the seat cushion and its frame
resonating on their own, a mass of 4.0 kg tuned to 7.0 Hz with 12 % damping (the same
seat for both subjects). Subject s01 has the catalog values, s02 differs by a few % per
parameter (``SUBJECT_FACTORS``). The model is linear, so all three magnitudes share the
parameters.

vertical/ : model ``vertical-7dof`` (catalog defaults) with the ischial seat spring
``k31`` softening with magnitude: Liu & Qiu's quadratic spring (eq. 2),
``T = k31 d - kn d|d|`` with ``kn = KN_ISCHIAL`` N/m^2. One subject, 0.5 and 2.0 m/s^2 rms:
the equivalent stiffness falls by about 4 % and 14 %.
"""

from __future__ import annotations

SEED = 20261215

# ---- lateral ------------------------------------------------------------------------
LATERAL_MODEL = "lateral-3dof-B"
LATERAL_MAGNITUDES = (0.30, 0.98, 1.92)        # unweighted rms, m/s^2 (y study e1..e3)
LATERAL_DURATION_S = 65.0
HIDDEN_EFFECT = {"effect": "attached_mass", "at": "base", "mass_kg": 4.0, "f0_hz": 7.0,
                 "zeta": 0.12}
# relative parameter changes of each subject (the catalog values times these)
SUBJECT_FACTORS = (
    {},                                                       # s01: the catalog values
    {"m_f": 1.00, "m1": 1.04, "m2": 0.97, "m3": 1.03, "k1": 0.95, "c1": 1.05,
     "k2": 1.03, "c2": 0.96, "k3": 1.02, "c3": 1.04},          # s02
)

# ---- vertical -----------------------------------------------------------------------
VERTICAL_MODEL = "vertical-7dof"
VERTICAL_MAGNITUDES = (0.5, 2.0)               # unweighted rms, m/s^2 (7-DOF study)
VERTICAL_DURATION_S = 65.0
SOFTENING_ELEMENT = "k31"                      # seat spring under the ischial tuberosities
KN_ISCHIAL = 7.0e6                             # N/m^2


def lateral_truth_spec():
    """The true lateral model: lateral-3dof-B with the cushion, built with extend()."""
    from seatfit.effects import apply_effects
    from seatfit.models.spec import load_model
    return apply_effects(load_model(LATERAL_MODEL), [HIDDEN_EFFECT])


def lateral_subject_params(spec):
    """Parameter values (name -> SI value) of each lateral subject."""
    return [{p.name: p.value * factors.get(p.name, 1.0) for p in spec.parameters.values()}
            for factors in SUBJECT_FACTORS]


def vertical_truth_spec():
    """The true vertical model: vertical-7dof with kn on the ischial spring k31."""
    from seatfit.effects import apply_effects
    from seatfit.models.spec import load_model
    return apply_effects(load_model(VERTICAL_MODEL),
                         [{"effect": "softening", "at": SOFTENING_ELEMENT, "kn": KN_ISCHIAL}])


# ---- localised ----------------------------------------------------------------------
# localised/ : model ``vertical-8dof-localised-nl`` (Liu & Qiu section 4.5): the seven
# seat-interface and viscera springs are quadratic softening springs (eq. 2,
# ``T = k0 d - kn d|d| + c d'``). k0 = Table 4's k0 (the study's 0.25 m/s^2 stiffnesses)
# but the viscera's (LOCALISED_KV), every other free parameter Table 2's value; kn =
# LOCALISED_KN_SCALE x Table 4's kn: the full Table 4 kn make the front-thigh spring lose
# its stiffness at 1.0 m/s^2 here (see tests/test_8dof_nonlinear.py), and so does
# 0.5 x Table 4 with this study's 1.0 m/s^2 record (the front thigh's stretch passes
# k0 / (2 kn), where its force peaks, too often); at 0.4 x only its largest peaks do.
# Two stiffnesses lie outside the Complex method's first bounds (half / double of
# Table 2): kfz = 64,537 N/m (4.7 x Table 2: two re-centrings) and ktx = 23,217 N/m
# (2.09 x: one). One subject, 0.25 / 0.5 / 1.0 m/s^2 rms, random vertical 0.25-30 Hz
# (section 4.5's excitation), 60 s; the statistically linearised stiffnesses fall with
# magnitude (k_eq / k0 of kfz about 0.95, 0.89, 0.77).
LOCALISED_MODEL = "vertical-8dof-localised-nl"
LOCALISED_FIT_MODEL = "vertical-8dof-localised"     # the linear model the config fits
LOCALISED_SEED = SEED + 2
LOCALISED_MAGNITUDES = (0.25, 0.5, 1.0)             # unweighted rms, m/s^2 (e1..e3)
LOCALISED_DURATION_S = 60.0
LOCALISED_FS_HZ = 200.0
LOCALISED_BAND_HZ = (0.25, 30.0)                    # flat random excitation band, Hz
LOCALISED_KN_SCALE = 0.4
LOCALISED_TABLE2 = dict(
    ktz=125424, kmz=13734, kfz=13734, kv=27400, ktx=11100, kmx=11100, kfx=11100,
    ctz=1010, cmz=80, cfz=80, cv=195, ctx=659, cmx=45, cfx=45,
    kjt=477, kj1=477, kj2=1040, kj3=1210, kj4=10,
    cjt=6.72, cj1=6.72, cj2=54.4, cj3=8.17, cj4=5)   # the fit's starts (Table 2)
LOCALISED_TABLE4 = dict(                            # k0 [N/m], kn [N/m^2]
    ktz=(86423, 5.18e7), kmz=(18873, 5.66e6), kfz=(64537, 3.87e7), ktx=(23217, 6.97e6),
    kmx=(18328, 1.10e7), kfx=(20052, 1.20e7), kv=(27216, 1.63e7))
LOCALISED_KV = 34000.0          # N/m: Tables 2 and 4 agree (~27,300); 1.24 x, so a fit moves it
LOCALISED_PARAMS = {**{k: float(v) for k, v in LOCALISED_TABLE2.items()},
                    **{k: float(k0) for k, (k0, _) in LOCALISED_TABLE4.items()},
                    "kv": LOCALISED_KV,
                    **{f"kn_{k}": LOCALISED_KN_SCALE * kn
                       for k, (_, kn) in LOCALISED_TABLE4.items()}}
LOCALISED_OUTSIDE_FIRST_BOUNDS = ("kfz", "ktx")


def localised_truth_spec():
    """The true localised model: vertical-8dof-localised-nl at LOCALISED_PARAMS."""
    from seatfit.models.spec import load_model
    return load_model(LOCALISED_MODEL).with_values(LOCALISED_PARAMS)
