"""What a diagnosis found (:class:`Diagnosis`), and the JSON ``seatfit diagnose --json``
prints of it."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..fit.metrics import SIGNIFICANT_DBIC
from ..fit.record import FitRecord
from .calibrate import Calibration
from .judge import significant
from .residuals import Failure
from .search import Candidate


@dataclass
class Diagnosis:
    objective: str
    baseline_value: float
    failures: list[Failure]
    trends: dict[str, float]
    identifiability: list[str]
    suggestions: list[Candidate]
    new_fits: list[FitRecord] = field(default_factory=list)
    refits: list[dict] = field(default_factory=list)   # units whose baseline was improved
    calibration: Calibration | None = None             # the bootstrap's threshold
    degenerate: list[dict] = field(default_factory=list)  # baseline.judged_baseline's

    @property
    def baseline_note(self) -> str | None:
        """The one line that says the stored baseline was not the best fit (or None)."""
        if not self.refits:
            return None
        return (f"the stored baseline was not the best fit: {len(self.refits)} unit(s) fit "
                "better; diagnosed from the better baseline")

    @property
    def threshold(self) -> float:
        return self.calibration.threshold if self.calibration else SIGNIFICANT_DBIC

    def as_json(self) -> dict:
        return {
            "baseline": {"objective": self.objective, "value": self.baseline_value,
                         "refits": self.refits, "note": self.baseline_note,
                         "degenerate": self.degenerate},
            "failures": [f.as_json() for f in self.failures],
            "suggestions": [{
                "effect": c.name, "at": c.at, "to": c.effect.get("to"),
                "direction": c.effect.get("direction"),
                "params": {k: float(v) for k, v in c.params.items()},
                "value_before": c.value_before, "value_after": c.value_after,
                "reduction": 1.0 - c.value_after / c.value_before if c.value_before > 0 else 0.0,
                "delta_bic": c.delta_bic, "effect_size_sigma": c.effect_size,
                "implausible": c.implausible, "ambiguous": c.ambiguous,
                "dominated": c.dominated,
                "shared": bool(c.shared), "footing": c.footing,
                "significant": significant(c, self.threshold)}
                for c in self.suggestions],
            "calibration": self.calibration.as_json() if self.calibration else None,
        }
