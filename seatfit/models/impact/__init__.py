"""Contact models for pelvis impact tests (MS, VG, HZ, HC, VO) and free-fall simulation.

The pelvis-impact study (seeds: ``pelvis-impact-contact-models.txt``) drops an effective
mass ``m = m_total/2`` from ``h = 5 cm`` onto a force plate; while the deflection
``δ > 0`` (m, positive into the floor) a normal-force law acts (Table 3)::

    MS  F = k δ                      eq. (2)   k [N/m]
    HZ  F = k δ^1.5                  eq. (3)   k [N/m^1.5]
    VG  F = k δ + b δ̇                eq. (4)   k [N/m], b [N·s/m]
    HC  F = k δ^1.5 + a δ^1.5 δ̇      eq. (5)   k [N/m^1.5], a [N·s/m^2.5]
    VO  F = k V(δ) (1 + a δ̇)         eq. (6)   k [N/m^3], a [s/m]
        V(δ) = π δ² (3R − δ)/3, the cap of a sphere of radius R = Circ_hip/(2π) below the floor

A law is data (:class:`ContactLaw`): an elastic part (``power``: k δ^n, or ``volume``:
k V), a damping part (``none``, ``viscous`` b δ̇, ``hunt_crossley`` a δ^n δ̇,
``volumetric`` k V a δ̇) and an optional stiffer second phase (``two_phase``:
+ k2 ⟨δ − d2⟩₊^n). The five catalog laws live in ``catalog/impact/*.yaml`` with Table 2's
regressions; :func:`load_law` reads them. The impact effects (:data:`LAW_EFFECTS`) turn one
law into a richer one: ``damping``, ``hertz_exponent``, ``two_phase``.

Conventions: SI inside; δ̇ > 0 while the body moves into the floor. The floor pushes but
never pulls: the force is clipped at 0 (a Voigt law's b δ̇ < −k δ on rebound would pull).
Gravity (g = 9.81 m/s², the study's value) acts on the effective mass throughout, also
during contact. The contact phase ends when δ returns to 0; the force is 0 afterwards
(no second impact is simulated).

Units of Table 2 (settled here; seeds/NOTES.md explains why they were in doubt; the
YAML files carry the same notes): characteristics BF in %, PW, TSTT and Circ_hip in cm.
MS, VG and HZ are SI as printed (HZ's k is what a least-squares fit of k δ^1.5 to MS's
linear loading curve over δ ≤ 3 cm gives: (8/7) k_MS / sqrt(0.03 m) = 2.21e5 vs 2.23e5
printed at BF = 30 %). HC's k and a are the printed numbers × 10^1.5 (as if δ had been
in decimetres): so read, the male k_HC = 2.25e5 N/m^1.5 equals HZ's k at BF = 30 %
within 1 % (HC = HZ plus dissipation), and HC's peak force falls below HZ's, as in the
study. VO's k is the printed number × 10³ (N/dm³ read as N/m³·10³, the same decimetre
reading of the volume); VO's a as printed (3.6e5 "s/m" at PW = 27 cm) has no unit
reading that gives a plausible a δ̇; it is scaled by 10⁻⁶ (a δ̇ ≈ 0.36 at 1 m/s). See
``tests/test_impact_models.py::test_table2_plausibility`` for the peak-force check.

Modules: ``laws`` (the force functions, :class:`ImpactParameter`, :class:`ContactLaw`),
``participants`` (:class:`Participant`, Table 2's regressions), ``catalog`` (loading and
resolving laws), ``effects`` (:data:`LAW_EFFECTS`) and ``fall`` (the free-fall
simulation).
"""

# CATALOG_DIR, ELASTIC and DAMPING: importable from here as before, outside __all__ as before
from .catalog import CATALOG_DIR, law_names, law_spec_problems, load_law, resolve_laws  # noqa: F401
from .effects import LAW_EFFECTS, add_effect, damping, hertz_exponent, two_phase
from .fall import DROP_HEIGHT_M, G_STUDY, ImpactSimulation, impact_speed, simulate
from .laws import (DAMPING, ELASTIC, ContactLaw, ImpactParameter, contact_force,  # noqa: F401
                   force_function, hc_force, hz_force, ms_force, sphere_cap_volume, vg_force,
                   vo_force)
from .participants import Participant, participant_values

__all__ = [
    "G_STUDY",
    "DROP_HEIGHT_M",
    "ImpactParameter",
    "ContactLaw",
    "Participant",
    "ImpactSimulation",
    "sphere_cap_volume",
    "ms_force",
    "vg_force",
    "hz_force",
    "hc_force",
    "vo_force",
    "contact_force",
    "force_function",
    "impact_speed",
    "simulate",
    "law_names",
    "load_law",
    "participant_values",
    "LAW_EFFECTS",
    "add_effect",
    "resolve_laws",
    "law_spec_problems",
    "damping",
    "hertz_exponent",
    "two_phase",
]
