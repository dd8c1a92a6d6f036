"""The participants of the pelvis-impact study and Table 2: a `Participant`'s
characteristics (units as measured) and `participant_values`, a law's parameter values
for one participant from the regressions its YAML file carries (units: see
:mod:`seatfit.models.impact`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from seatfit.errors import ModelError

from .laws import ContactLaw, ImpactParameter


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
