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
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from seatfit.checks import bounds_problem, closest
from seatfit.errors import ModelError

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

G_STUDY = 9.81          # m/s^2, the study's gravity
DROP_HEIGHT_M = 0.05    # m, soft tissue over the hip 5 cm above the plate
CATALOG_DIR = Path(__file__).with_name("catalog") / "impact"

ELASTIC = ("power", "volume")
DAMPING = ("none", "viscous", "hunt_crossley", "volumetric")


# -- the five laws as pure functions -----------------------------------------------------
def sphere_cap_volume(delta, radius):
    """Volume of a sphere of radius ``radius`` (m) below a plane it penetrates by ``delta`` (m).

    ``V = π δ² (3R − δ)/3`` in m³ for ``0 ≤ δ ≤ 2R``; 0 for ``δ ≤ 0``; the whole sphere
    beyond ``2R``.
    """
    d = np.clip(np.asarray(delta, dtype=float), 0.0, 2.0 * np.asarray(radius, dtype=float))
    return np.pi * d ** 2 * (3.0 * radius - d) / 3.0


def _pos(delta):
    return np.maximum(np.asarray(delta, dtype=float), 0.0)


def ms_force(delta, k):
    """Mass–spring, eq. (2): ``F = k δ`` (N); k in N/m, δ in m; 0 out of contact."""
    return k * _pos(delta)


def vg_force(delta, rate, k, b):
    """Voigt, eq. (4): ``F = k δ + b δ̇`` (N), clipped at 0; b in N·s/m, δ̇ in m/s."""
    d = _pos(delta)
    return np.where(d > 0, np.maximum(k * d + b * rate, 0.0), 0.0)


def hz_force(delta, k):
    """Hertz, eq. (3): ``F = k δ^1.5`` (N); k in N/m^1.5."""
    return k * _pos(delta) ** 1.5


def hc_force(delta, rate, k, a):
    """Hunt–Crossley, eq. (5): ``F = k δ^1.5 + a δ^1.5 δ̇`` (N), clipped at 0; a in N·s/m^2.5."""
    d15 = _pos(delta) ** 1.5
    return np.maximum(d15 * (k + a * rate), 0.0)


def vo_force(delta, rate, k, a, radius):
    """Volumetric, eq. (6): ``F = k V (1 + a δ̇)`` (N), clipped at 0; k in N/m³, a in s/m."""
    return np.maximum(k * sphere_cap_volume(delta, radius) * (1.0 + a * rate), 0.0)


# -- law descriptions --------------------------------------------------------------------
@dataclass(frozen=True)
class ImpactParameter:
    """One parameter of a contact law: value, bounds, units, and where the value comes from.

    ``regression`` (optional) gives the value per participant: ``{variable, slope,
    intercept}`` (value = intercept + slope · variable) or ``{by_sex: {male, female}}``,
    with ``to_si`` the factor from the printed number to SI (see the module notes).
    """

    name: str
    value: float
    bounds: tuple[float, float]
    units: str
    vary: bool = True
    regression: Mapping[str, Any] | None = None
    description: str = ""

    def __post_init__(self):
        lo, hi = self.bounds
        if problem := bounds_problem(lo, hi):
            raise ModelError(f"parameter {self.name} bounds: {problem}")
        if not lo <= self.value <= hi:
            raise ModelError(f"parameter {self.name}: value {self.value:g} outside its bounds "
                             f"[{lo:g}, {hi:g}]")


@dataclass(frozen=True)
class ContactLaw:
    """A normal-force law: elastic part, damping part, optional stiffer second phase.

    Parameters by part (SI): ``power`` k [N/m^n], n [1]; ``volume`` k [N/m³], R [m];
    ``viscous`` b [N·s/m]; ``hunt_crossley`` a [N·s/m^(n+1)]; ``volumetric`` a [s/m];
    ``two_phase`` k2 [N/m^n, or N/m³ for volume], d2 [m].
    """

    name: str
    elastic: str
    damping: str
    parameters: Mapping[str, ImpactParameter]
    two_phase: bool = False
    description: str = ""
    effects: tuple[str, ...] = ()

    def __post_init__(self):
        if self.elastic not in ELASTIC:
            raise ModelError(f"law {self.name}: elastic {self.elastic!r} must be one of {', '.join(ELASTIC)}")
        if self.damping not in DAMPING:
            raise ModelError(f"law {self.name}: damping {self.damping!r} must be one of {', '.join(DAMPING)}")
        need = set(self.required())
        have = set(self.parameters)
        if need != have:
            missing, extra = sorted(need - have), sorted(have - need)
            raise ModelError(f"law {self.name}: parameters missing {missing or '[]'}, unexpected {extra or '[]'}")

    def required(self) -> tuple[str, ...]:
        names = ["k", "n"] if self.elastic == "power" else ["k", "R"]
        names += {"none": [], "viscous": ["b"], "hunt_crossley": ["a"], "volumetric": ["a"]}[self.damping]
        if self.two_phase:
            names += ["k2", "d2"]
        return tuple(names)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(self.parameters)

    @property
    def varying(self) -> tuple[str, ...]:
        return tuple(n for n, p in self.parameters.items() if p.vary)

    def values(self) -> dict[str, float]:
        return {n: p.value for n, p in self.parameters.items()}

    def with_values(self, **values: float) -> "ContactLaw":
        """A copy with new values (bounds checked)."""
        unknown = set(values) - set(self.parameters)
        if unknown:
            raise ModelError(f"law {self.name}: unknown parameters {sorted(unknown)}; "
                             f"valid: {', '.join(self.parameters)}")
        params = {n: replace(p, value=float(values.get(n, p.value))) for n, p in self.parameters.items()}
        return replace(self, parameters=params)

    def with_parameters(self, **updates: Mapping[str, Any]) -> "ContactLaw":
        """A copy with some parameter fields replaced, e.g. ``k={"bounds": (0, 1e6)}``."""
        params = dict(self.parameters)
        for n, fields in updates.items():
            if n not in params:
                raise ModelError(f"law {self.name}: unknown parameter {n!r}")
            params[n] = replace(params[n], **fields)
        return replace(self, parameters=params)

    def force(self, delta, rate, values: Mapping[str, Any] | None = None):
        """Normal force (N) at deflection ``delta`` (m) and rate (m/s); see :func:`contact_force`."""
        return contact_force(self, delta, rate, self.values() if values is None else values)


def _power_function(n):
    """``d -> d**n`` for d >= 0; the common exponents 1 and 1.5 computed cheaply."""
    n = np.asarray(n, dtype=float)
    if n.size and np.all(n == n.flat[0]):
        n0 = float(n.flat[0])
        if n0 == 1.0:
            return lambda d: d
        if n0 == 1.5:
            return lambda d: d * np.sqrt(d)
        return lambda d: d ** n0
    return lambda d: d ** n


def force_function(law: ContactLaw, values: Mapping[str, Any]):
    """``f(delta, rate) -> force`` for fixed parameter values (numbers or (n_sets,) arrays).

    Built once per simulation so the RK4 loop does no dictionary look-ups.
    """
    k = np.asarray(values["k"], dtype=float)
    if law.elastic == "power":
        pw = _power_function(values["n"])

        def elastic(d):
            dn = pw(d)
            return k * dn, dn
    else:
        R = np.asarray(values["R"], dtype=float)

        def elastic(d):
            return k * sphere_cap_volume(d, R), None
    if law.two_phase:
        k2 = np.asarray(values["k2"], dtype=float)
        d2 = np.asarray(values["d2"], dtype=float)
        if law.elastic == "power":
            def second(d):
                return k2 * pw(np.maximum(d - d2, 0.0))
        else:
            def second(d):
                return k2 * sphere_cap_volume(d - d2, R)
    else:
        second = None
    kind = law.damping
    if kind == "viscous":
        c = np.asarray(values["b"], dtype=float)
    elif kind in ("hunt_crossley", "volumetric"):
        c = np.asarray(values["a"], dtype=float)

    def force(delta, rate):
        delta = np.asarray(delta, dtype=float)
        d = np.maximum(delta, 0.0)
        fe, dn = elastic(d)
        if kind == "none":
            f = fe
        elif kind == "viscous":
            f = fe + c * rate
        elif kind == "hunt_crossley":
            f = fe + c * (dn if dn is not None else d * np.sqrt(d)) * rate
        else:  # volumetric: k V (1 + a rate)
            f = fe * (1.0 + c * rate)
        if second is not None:
            f = f + second(d)
        f = np.maximum(f, 0.0)
        return np.where(delta > 0, f, 0.0)

    return force


def contact_force(law: ContactLaw, delta, rate, values: Mapping[str, Any]):
    """Normal force (N) of ``law`` for arrays broadcasting together.

    ``values`` maps each parameter to a number or an array of parameter sets (n_sets,).
    The force is 0 for δ ≤ 0 and never negative.
    """
    return force_function(law, values)(delta, rate)


# -- participants and Table 2 ------------------------------------------------------------
@dataclass(frozen=True)
class Participant:
    """Characteristics from the participants table (units as the study measured them)."""

    id: str
    sex: str                 # "male" | "female"
    mass_kg: float
    height_m: float = math.nan
    bmi_kg_m2: float = math.nan
    bf_pct: float = math.nan
    tstt_cm: float = math.nan
    pw_cm: float = math.nan
    circ_hip_cm: float = math.nan

    @property
    def effective_mass_kg(self) -> float:
        """Half the body mass (Table 2)."""
        return 0.5 * self.mass_kg

    @property
    def pelvis_radius_m(self) -> float:
        """Half the pelvis diameter Circ_hip/π (Table 2), m."""
        return self.circ_hip_cm / 100.0 / math.pi / 2.0


def _regress(law: str, p: ImpactParameter, who: Participant) -> float:
    reg = p.regression
    if not reg:
        return p.value
    scale = float(reg.get("to_si", 1.0))
    if "by_sex" in reg:
        try:
            raw = float(reg["by_sex"][who.sex])
        except KeyError:
            raise ModelError(f"{law}.{p.name}: no value for sex {who.sex!r} (participant {who.id}); "
                             "use male or female") from None
    elif "variable" in reg:
        var = reg["variable"]
        x = getattr(who, var, None)
        if x is None:
            raise ModelError(f"{law}.{p.name}: unknown regression variable {var!r}")
        if not math.isfinite(x):
            raise ModelError(f"{law}.{p.name}: participant {who.id} has no {var}; add it to the "
                             "participants table")
        raw = float(reg["intercept"]) + float(reg["slope"]) * x
    elif reg.get("from") == "pelvis_radius_m":
        raw = who.pelvis_radius_m
    else:
        raise ModelError(f"{law}.{p.name}: regression needs by_sex, variable or from")
    return raw * scale


def participant_values(law: ContactLaw, who: Participant) -> dict[str, float]:
    """Parameter values of ``law`` for one participant from Table 2's regressions (SI).

    A regression that falls outside a parameter's bounds (e.g. HC's a < 0 for PW > 34.8 cm)
    is clipped to the bound: a negative damping or stiffness has no physical meaning.
    """
    out = {}
    for n, p in law.parameters.items():
        v = _regress(law.name, p, who)
        out[n] = float(np.clip(v, *p.bounds))
    return out


# -- catalog -----------------------------------------------------------------------------
def law_names() -> tuple[str, ...]:
    """Catalog impact laws (``impact-MS`` ...)."""
    return tuple(sorted(p.stem for p in CATALOG_DIR.glob("*.yaml")))


def _law_from_dict(raw: Mapping[str, Any], where: str) -> ContactLaw:
    try:
        law = raw["law"]
        params = {}
        for name, p in raw["parameters"].items():
            bounds = tuple(float(b) for b in p["bounds"])
            params[name] = ImpactParameter(
                name=name, value=float(p["value"]), bounds=bounds, units=str(p["units"]),
                vary=bool(p.get("vary", True)), regression=p.get("regression"),
                description=str(p.get("description", "")))
        return ContactLaw(name=str(raw["name"]), elastic=law["elastic"], damping=law["damping"],
                          two_phase=bool(law.get("two_phase", False)), parameters=params,
                          description=str(raw.get("description", "")))
    except (KeyError, TypeError, ValueError) as exc:
        raise ModelError(f"{where}: invalid impact law ({type(exc).__name__}: {exc}); see "
                         "seatfit/models/catalog/impact/README.md") from None


def load_law(name_or_path: str | Path) -> ContactLaw:
    """A catalog impact law (``impact-HC``, or ``HC``) or a law YAML file."""
    text = str(name_or_path)
    path = Path(text)
    if not path.suffix:
        stem = text if text.startswith("impact-") else f"impact-{text}"
        path = CATALOG_DIR / f"{stem}.yaml"
        if not path.is_file():
            raise ModelError(f"unknown impact law {text!r}; valid: {', '.join(law_names())}")
    if not path.is_file():
        raise ModelError(f"{path}: impact law file not found")
    try:
        raw = yaml.safe_load(path.read_text(encoding="utf-8"))
    except yaml.YAMLError as exc:
        raise ModelError(f"{path}: not valid YAML: {str(exc).splitlines()[0]}") from None
    if not isinstance(raw, dict):
        raise ModelError(f"{path}: expected a mapping with name, law and parameters")
    return _law_from_dict(raw, str(path))


# -- simulation --------------------------------------------------------------------------
def impact_speed(drop_height_m: float = DROP_HEIGHT_M, g: float = G_STUDY) -> float:
    """Speed (m/s) at first contact after free fall from rest through ``drop_height_m``."""
    return math.sqrt(2.0 * g * drop_height_m)


@dataclass(frozen=True)
class ImpactSimulation:
    """Simulated contact, sampled at ``t_s`` (s after first contact).

    ``force``, ``delta`` (m) and ``rate`` (m/s) have shape (n_sets, n_t); ``t_end_s``
    (n_sets,) is when δ returned to 0 (NaN if still in contact at the end) and
    ``rebound_speed`` (m/s, upward) the speed then.
    """

    t_s: np.ndarray
    force: np.ndarray
    delta: np.ndarray
    rate: np.ndarray
    t_end_s: np.ndarray
    rebound_speed: np.ndarray
    impact_speed: float


def _broadcast_values(law: ContactLaw, values: Mapping[str, Any] | None, n_sets: int | None):
    vals = law.values() if values is None else {**law.values(), **values}
    unknown = set(vals) - set(law.parameters)
    if unknown:
        raise ModelError(f"law {law.name}: unknown parameters {sorted(unknown)}")
    arrs = {k: np.atleast_1d(np.asarray(v, dtype=float)) for k, v in vals.items()}
    sizes = {a.size for a in arrs.values()} - {1}
    if n_sets is not None:
        sizes |= {n_sets}
    if len(sizes) > 1:
        raise ModelError(f"law {law.name}: parameter arrays have different lengths {sorted(sizes)}")
    n = sizes.pop() if sizes else 1
    return {k: np.broadcast_to(a.reshape(-1), (n,)) if a.size == 1 else a.reshape(-1) for k, a in arrs.items()}, n


def simulate(law: ContactLaw, mass_kg, *, fs: float, duration_s: float, values=None,
             t0_s: float = 0.0, substeps: int = 4, drop_height_m: float = DROP_HEIGHT_M,
             g: float = G_STUDY, impact_speed_ms: float | None = None) -> ImpactSimulation:
    """Free fall then contact, by fixed-step RK4, for many parameter sets at once.

    The fall is exact (constant acceleration): contact starts at ``t = 0`` with speed
    ``sqrt(2 g h)``. In contact ``m δ̈ = m g − F(δ, δ̇)``; the phase ends when δ returns to 0
    (the crossing is located by linear interpolation within the step).

    Parameters
    ----------
    law : ContactLaw
    mass_kg : float or ndarray (n_sets,)
        Effective mass, kg.
    fs : float
        Output sampling rate, Hz; outputs at ``t0_s + i/fs``.
    duration_s : float
        Output span after ``t0_s``, s.
    values : mapping, optional
        Parameter name -> value or array (n_sets,); defaults to the law's values.
    t0_s : float
        First output time after contact, ``0 <= t0_s < 1/fs``.
    substeps : int
        RK4 steps per output sample.
    drop_height_m, g : float
        Fall height (m) and gravity (m/s²).
    impact_speed_ms : float, optional
        Contact speed instead of ``sqrt(2 g h)``.
    """
    if not (fs > 0 and duration_s > 0):
        raise ModelError(f"simulate: {fs=} and {duration_s=} must be > 0")
    if not 0.0 <= t0_s < 1.0 / fs:
        raise ModelError(f"simulate: {t0_s=} must lie in [0, 1/fs)")
    if int(substeps) < 1:
        raise ModelError(f"simulate: {substeps=} must be >= 1")
    m_arr = np.atleast_1d(np.asarray(mass_kg, dtype=float)).reshape(-1)
    vals, n = _broadcast_values(law, values, m_arr.size if m_arr.size > 1 else None)
    m = np.broadcast_to(m_arr, (n,)) if m_arr.size == 1 else m_arr
    if (m <= 0).any():
        raise ModelError("simulate: effective mass must be > 0")
    v0 = impact_speed(drop_height_m, g) if impact_speed_ms is None else float(impact_speed_ms)
    n_out = int(math.floor(duration_s * fs + 1e-9)) + 1
    h = 1.0 / (fs * substeps)

    d = np.zeros(n)
    v = np.full(n, v0)
    done = np.zeros(n, bool)
    t_end = np.full(n, np.nan)
    v_end = np.full(n, np.nan)
    D = np.zeros((n, n_out))
    V = np.zeros((n, n_out))
    F = np.zeros((n, n_out))

    force = force_function(law, vals)
    inv_m = 1.0 / m

    def acc(dd, vv):
        return g - force(dd, vv) * inv_m

    def step(dd, vv, hh, t_now):
        k1d, k1v = vv, acc(dd, vv)
        k2d, k2v = vv + 0.5 * hh * k1v, acc(dd + 0.5 * hh * k1d, vv + 0.5 * hh * k1v)
        k3d, k3v = vv + 0.5 * hh * k2v, acc(dd + 0.5 * hh * k2d, vv + 0.5 * hh * k2v)
        k4d, k4v = vv + hh * k3v, acc(dd + hh * k3d, vv + hh * k3v)
        dn = dd + hh / 6.0 * (k1d + 2 * k2d + 2 * k3d + k4d)
        vn = vv + hh / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v)
        ended = (dn <= 0.0) & ~done
        if ended.any():
            frac = dd[ended] / (dd[ended] - dn[ended])
            t_end[ended] = t_now + frac * hh
            v_end[ended] = -(vv[ended] + frac * (vn[ended] - vv[ended]))
            done[ended] = True
        if done.any():
            dn = np.where(done, 0.0, dn)
            vn = np.where(done, 0.0, vn)
        return dn, vn

    t = 0.0
    if t0_s > 0:
        hh = t0_s / substeps
        for _ in range(substeps):
            d, v = step(d, v, hh, t)
            t += hh
    for i in range(n_out):
        if i > 0:
            for _ in range(substeps):
                d, v = step(d, v, h, t)
                t += h
        D[:, i], V[:, i] = d, v
        F[:, i] = np.where(done, 0.0, force(d, v))
    t_out = t0_s + np.arange(n_out) / fs
    return ImpactSimulation(t_out, F, D, V, t_end, v_end, v0)


# -- effects: law -> richer law -----------------------------------------------------------
def _named(law: ContactLaw, effect: str, **changes) -> ContactLaw:
    return replace(law, name=f"{law.name}+{effect}", effects=law.effects + (effect,), **changes)


def damping(law: ContactLaw, value: float | None = None) -> ContactLaw:
    """Add dissipation: MS -> Voigt (b δ̇), a power law -> Hunt–Crossley (a δ^n δ̇), VO -> volumetric.

    ``value`` is the first guess (SI); by default b = 500 N·s/m, a = k (α = 1 s/m), a = 0.3 s/m.
    """
    if law.damping != "none":
        raise ModelError(f"law {law.name} already has {law.damping} damping; the damping effect "
                         "adds it to an undamped law")
    params = dict(law.parameters)
    k = law.parameters["k"].value
    if law.elastic == "volume":
        kind, p = "volumetric", ImpactParameter("a", 0.3 if value is None else value, (0.0, 20.0), "s/m",
                                                description="volumetric damping (effect)")
    elif law.parameters["n"].vary or law.parameters["n"].value != 1.0:
        kind, p = "hunt_crossley", ImpactParameter("a", k if value is None else value, (0.0, 20.0 * k),
                                                   "N*s/m^(n+1)", description="Hunt-Crossley damping (effect)")
    else:
        kind, p = "viscous", ImpactParameter("b", 500.0 if value is None else value, (0.0, 5000.0),
                                             "N*s/m", description="viscous damping (effect)")
    params[p.name] = p
    return _named(law, "damping", damping=kind, parameters=params)


def hertz_exponent(law: ContactLaw, bounds: tuple[float, float] = (1.0, 2.5)) -> ContactLaw:
    """Let the exponent n of a power law vary (k then has units N/m^n)."""
    if law.elastic != "power":
        raise ModelError(f"law {law.name}: hertz_exponent needs a power-law elastic part, not {law.elastic}")
    n = law.parameters["n"]
    if n.vary:
        raise ModelError(f"law {law.name}: the exponent n already varies")
    lo, hi = bounds
    p = ImpactParameter("n", float(np.clip(n.value, lo, hi)), (lo, hi), "1",
                        description="contact exponent (effect)")
    return _named(law, "hertz_exponent", parameters={**law.parameters, "n": p})


def two_phase(law: ContactLaw, d2: float = 0.02, k2: float | None = None) -> ContactLaw:
    """Add a stiffer second phase engaging at depth d2 (m): + k2 ⟨δ − d2⟩₊^n.

    The soft tissue over the trochanter compresses first; then a stiffer structure takes
    over (the "shoulder" of the study's Fig. 14). First guess k2 = 2 k.
    """
    if law.two_phase:
        raise ModelError(f"law {law.name} already has two phases")
    k = law.parameters["k"]
    k2v = 2.0 * k.value if k2 is None else k2
    units = k.units
    params = {**law.parameters,
              "k2": ImpactParameter("k2", k2v, (0.0, max(50.0 * k.value, 10 * k2v)), units,
                                    description="second-phase stiffness (effect)"),
              "d2": ImpactParameter("d2", d2, (0.002, 0.10), "m",
                                    description="depth where the second phase engages (effect)")}
    return _named(law, "two_phase", two_phase=True, parameters=params)


LAW_EFFECTS = {"damping": damping, "hertz_exponent": hertz_exponent, "two_phase": two_phase}


def add_effect(law: ContactLaw, effect: str, **options) -> ContactLaw:
    """Apply the named impact effect (``damping``, ``hertz_exponent``, ``two_phase``)."""
    try:
        fn = LAW_EFFECTS[effect]
    except KeyError:
        raise ModelError(f"unknown impact effect {effect!r}; valid: {', '.join(LAW_EFFECTS)}") from None
    try:
        return fn(law, **options)
    except TypeError as exc:
        raise ModelError(f"impact effect {effect}: {exc}") from None


def resolve_laws(specs: Iterable[str], effects: Iterable[str] = ()) -> tuple[dict[str, ContactLaw], list[str]]:
    """Law specs (``MS``, ``impact-HC``, ``HC+two_phase``) -> ({label: law}, skipped variants).

    Each of ``effects`` also makes a variant ``<law>+<effect>`` of every law; a variant the
    effect does not apply to (damping on a damped law) is skipped and listed.
    """
    laws: dict[str, ContactLaw] = {}
    for spec in specs:
        spec = str(spec).strip()
        if not spec:
            continue
        base, *chain = spec.split("+")
        law = load_law(base)
        for e in chain:
            law = add_effect(law, e)
        laws[law.name.removeprefix("impact-")] = law
    if not laws:
        raise ModelError("no impact laws given; name some of MS, VG, HZ, HC, VO")
    skipped = []
    for label, law in list(laws.items()):
        for e in effects:
            try:
                variant = add_effect(law, e)
            except ModelError:
                skipped.append(f"{label}+{e}")
                continue
            laws.setdefault(variant.name.removeprefix("impact-"), variant)
    return laws, skipped


def law_spec_problems(laws: Iterable[str], effects: Iterable[str] = ()) -> list[tuple[str, str]]:
    """(config key, problem) for every unknown law or effect name in the ``impact.laws``
    specs (``HC+two_phase``) and ``impact.effects`` of a study config."""
    known = [n.removeprefix("impact-") for n in law_names()]
    problems = []
    for i, spec in enumerate(laws):
        base_law, *chain = spec.split("+")
        short = base_law.removeprefix("impact-")
        if short not in known:
            problems.append((f"impact.laws[{i}]", f"unknown impact law '{base_law}'"
                             f"{closest(short, known)}; valid: {', '.join(known)}"))
        problems += [(f"impact.laws[{i}]", _unknown_effect(e)) for e in chain
                     if e not in LAW_EFFECTS]
    problems += [(f"impact.effects[{i}]", _unknown_effect(e)) for i, e in enumerate(effects)
                 if e not in LAW_EFFECTS]
    return problems


def _unknown_effect(name: str) -> str:
    return (f"unknown impact effect '{name}'{closest(name, LAW_EFFECTS)}; "
            f"valid: {', '.join(LAW_EFFECTS)}")
