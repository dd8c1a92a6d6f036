"""The contact laws: the five of Table 3 (MS, VG, HZ, HC, VO) as pure force functions,
and a law as data: `ImpactParameter` (value, bounds, units, Table 2 regression) and
`ContactLaw` (elastic part, damping part, optional second phase), with
`force_function` / `contact_force` giving the normal force of any law for many
parameter sets at once."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from seatfit.checks import bounds_problem
from seatfit.errors import ModelError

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
    with ``to_si`` the factor from the printed number to SI (see the notes of
    :mod:`seatfit.models.impact`).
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
