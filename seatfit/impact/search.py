"""The impact error ladder: from the user's contact law, add what is missing, rung by rung.

The impact counterpart of :mod:`seatfit.diagnose` (which works on FRF fits). The start
is the law of ``--model``, else the first of the config's ``impact.laws`` (MS in the
sample config). At each rung every candidate one step richer than the current law is
fitted to every participant's mean curve:

* each impact effect not yet applied (:data:`seatfit.models.impact.LAW_EFFECTS`:
  ``damping``, ``hertz_exponent``, ``two_phase``);
* each other catalog law of the same geometry (elastic part) and parameter count with
  the same effects: a switch of exponent or kind of damping as the catalog expresses it
  (MS -> HZ, VG -> HC, or MS+damping -> HZ+damping, which is the catalog's HC). VO
  (a sphere's volume) is a change of geometry, not one step: it is not tried.

A candidate whose structure was already tried is left out; one with the structure of a
catalog law is that law (MS+damping is VG, HZ+damping is HC; the effects then chain on
it: HC+two_phase).

Nuisance: every law, the start's included, also fits each trial's contact-time offset
and impact speed (:data:`seatfit.impact.fit.NUISANCE`, bounded by
:func:`~seatfit.impact.fit.nuisance_bounds`: ±1.5 samples about the nominal half sample,
±:data:`~seatfit.impact.fit.SPEED_REL_UNCERTAINTY` of ``sqrt(2 g h)``, or the panel's
``speed_rel_uncertainty``); a mean curve is modelled as the mean of its trials' curves,
the offsets started from :func:`~seatfit.impact.fit.offset_guess`. Where the contact
falls within a sample and the drop height scatters, a law that cannot shift or scale its
curve would otherwise buy that with any added parameter. They count in BIC (2 per trial);
being the same for every law, they cancel in ΔBIC.

Score: the fit's scaled residual has the 2-norm Err_RMSE (% of the mean force, see
:func:`seatfit.impact.fit.rmse_scale`). Candidates are compared by BIC summed over the
participants, ``Σ_i n_i ln(SSR_i/n_i) + p ln n_i`` (SSR in N² over the window of n_i
samples, p the fitted parameters per participant, nuisance included), so a candidate
with more parameters must buy its fall in error. The best candidate by BIC becomes the
next rung if it lowers the mean Err_RMSE and its ΔBIC < :data:`SIGNIFICANT_DBIC`; the
search stops when none does or no candidate is left.

Nested candidates: a candidate that contains the current law (an added effect; a switch
does not) starts, among its starts, from the current fit itself: the current values
(its exponent included) with the added parameter where it reproduces the current law
exactly (damping 0, second-phase stiffness 0, the current exponent). Its fitted SSR is
therefore never above the current law's, participant by participant; should the
reported evaluation find it above, the current-equivalent point is kept
(:func:`fit_candidate`).

Fits: all participants × start values of a candidate at once, by the Levenberg–Marquardt
iteration vectorised over them that the multistart fit uses
(:mod:`seatfit.fit.optimizers.batched_lm`; :func:`fit_batch`: one batched simulation per
iteration, trial points with their Jacobian, in the unit box of the bounds);
several starts for each new parameter (exponent, damping, second-phase depth and
stiffness), each participant's best kept. Searched at :data:`SEARCH_SUBSTEPS` RK4 steps
per sample; the errors reported are :func:`~seatfit.impact.metrics.impact_errors` of the
curve simulated at the fitted values with the impact stage's default 4 substeps, on to
each curve's own first minimum (:func:`~seatfit.impact.fit.simulate_own_window`).
"""

from __future__ import annotations

import functools
import itertools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from seatfit.errors import DataError, FitError, ModelError
from seatfit.fit.metrics import SIGNIFICANT_DBIC
from seatfit.fit.optimizers import batched_lm
from seatfit.fit.optimizers.base import Scaler
from seatfit.impact.fit import (HORIZON_CAP_S, NUISANCE, SPEED_REL_UNCERTAINTY, n_trials, nuisance_bounds, offset_guess,
                                rmse_scale, simulate_own_window, simulate_reference)
from seatfit.impact.metrics import METRICS, impact_errors
from seatfit.impact.segment import Corridor
from seatfit.jsonable import finite
from seatfit.models.impact import LAW_EFFECTS, ContactLaw, Participant, law_names, participant_values, resolve_laws

__all__ = ["SIGNIFICANT_DBIC", "ImpactPanel", "Rung", "Step", "fit_batch", "fit_candidate", "search", "start_law",
           "as_json"]

SEARCH_SUBSTEPS = 2             # RK4 steps per sample while searching (reported errors: 4)
MAXITER = 30                    # Levenberg–Marquardt iterations
FTOL = 1e-4                     # stop when an accepted step lowers SSR by less than this, relative
PRUNE_AFTER, PRUNE_RATIO = 5, 1.5   # then drop starts whose SSR exceeds 1.5 x their participant's best
DIFF_STEP = 1e-6                # forward-difference step in the unit box
MAX_RUNGS = 6
NESTED_RTOL = 1e-9              # a nested candidate's SSR may exceed its parent's by this (rounding)
# start values of new parameters
EXPONENTS = (1.25, 1.5, 2.0)            # hertz_exponent
VISCOUS_B_NS_M = (300.0, 1500.0)        # viscous b
DAMPING_ALPHA_S_M = (0.5, 2.5)          # Hunt–Crossley a = α k; volumetric a = α
D2_FRACTIONS = (0.35, 0.6)              # second-phase depth, of the current peak deflection
K2_FACTORS = (1.0, 4.0)                 # second-phase stiffness, of k
READINGS = {
    "damping": "the soft tissue dissipates energy (viscoelastic): timing and impulse improve",
    "hertz_exponent": "the force grows other than as δ^n of the law: the contact geometry "
                      "(sphere on plane: 1.5)",
    "two_phase": "soft tissue first, then a stiffer structure takes over (the shoulder of the "
                 "study's Fig. 14)",
    "switch": "the catalog law of this exponent and damping",
}


@dataclass(frozen=True)
class ImpactPanel:
    """The participants a diagnosis fits: ids, corridors (one sampling rate) and characteristics."""

    ids: tuple[str, ...]
    refs: tuple[Corridor, ...]
    people: tuple[Participant, ...]
    speed_rel_uncertainty: float = SPEED_REL_UNCERTAINTY     # of the impact speed, relative

    def __post_init__(self):
        rates = {r.fs for r in self.refs}
        if len(rates) > 1:
            raise DataError(f"impact diagnose: the participants' trials are sampled at different rates "
                            f"{sorted(rates)} Hz; resample the logs to one rate")

    @property
    def masses_kg(self) -> np.ndarray:
        return np.array([p.effective_mass_kg for p in self.people])

    def nuisance(self) -> dict[str, tuple[float, float, float]]:
        """{name: (nominal, lower, upper)} of the nuisance parameters."""
        return nuisance_bounds(self.refs[0].fs, speed_rel=self.speed_rel_uncertainty)

    @property
    def n_trials(self) -> np.ndarray:
        """Trials averaged in each participant's mean curve (each has its own nuisance)."""
        return np.array([n_trials(r) for r in self.refs])


@dataclass
class Rung:
    """A law fitted to every participant: values, the five errors, BIC."""

    spec: str                            # as in impact.laws: MS, HZ+damping, ...
    law: ContactLaw
    added: str                           # what changed from the rung below ("start", "+damping", "switch to HZ")
    like: str                            # the catalog law of the same structure, or ""
    values: list[dict[str, float]]       # per participant
    errors: list[dict[str, float]]       # per participant, %
    peak_deflection_m: np.ndarray        # per participant, at the fitted values
    bic: float
    nuisance: list[dict[str, float]] = field(default_factory=list)   # per participant: offset_s, speed_ms
    ssr: np.ndarray = field(default_factory=lambda: np.zeros(0))     # per participant, N² over the window
    notes: list[str] = field(default_factory=list)

    @property
    def n_params(self) -> int:
        """The law's fitted parameters (the nuisance not counted)."""
        return len(self.law.varying)

    def _finite(self, metric: str) -> np.ndarray:
        v = np.array([e[metric] for e in self.errors], dtype=float)
        return v[np.isfinite(v)]

    def mean(self, metric: str) -> float:
        """Mean across the participants where the error is defined (Err_imp may not be)."""
        v = self._finite(metric)
        return float(v.mean()) if v.size else math.nan

    def sd(self, metric: str) -> float:
        v = self._finite(metric)
        return float(np.std(v, ddof=1)) if v.size > 1 else math.nan

    def as_json(self, reference_bic: float | None = None) -> dict:
        key = "switch" if self.added.startswith("switch") else self.added.lstrip("+")
        out = {"law": self.spec, "added": self.added, "like": self.like, "n_params": self.n_params,
               "n_nuisance": sum(len(v) for nz in self.nuisance for v in nz.values()), "reading": READINGS.get(key, ""), "notes": list(self.notes),
               "mean": {m: finite(self.mean(m)) for m in METRICS},
               "sd": {m: finite(self.sd(m)) for m in METRICS}, "bic": self.bic}
        if reference_bic is not None:
            out["delta_bic"] = self.bic - reference_bic
        return out


@dataclass
class Step:
    """One rung of the search: the law it started from and every candidate tried."""

    current: Rung
    candidates: list[Rung] = field(default_factory=list)
    chosen: Rung | None = None


# -- laws and their structure ------------------------------------------------------------
def _law(spec: str) -> ContactLaw:
    laws, _ = resolve_laws([spec])
    return next(iter(laws.values()))


def start_law(spec: str) -> str:
    """A law spec to start the search from, normalised (``impact-HC+damping`` ->
    ``HC+damping``); an unknown law or effect raises ModelError here, before the work."""
    _law(spec)
    base, chain = _parts(spec)
    return "+".join([base, *chain])


def _signature(law: ContactLaw) -> tuple:
    n = law.parameters.get("n")
    fixed_n = None if n is None or n.vary else float(n.value)
    return (law.elastic, law.damping, law.two_phase, tuple(sorted(law.varying)), fixed_n)


@functools.lru_cache(maxsize=1)
def _catalog() -> dict[tuple, str]:
    """Structure signature -> catalog short name (MS, VG, HZ, HC, VO)."""
    return {_signature(_law(n)): n.removeprefix("impact-") for n in law_names()}


def _parts(spec: str) -> tuple[str, list[str]]:
    base, *chain = spec.split("+")
    return base.removeprefix("impact-"), chain


def _candidates(current: str, seen: set) -> list[tuple[str, ContactLaw, str]]:
    """(spec, law, what changed) one step from ``current``; structures in ``seen`` left out."""
    base, chain = _parts(current)
    specs = [("+".join([base, *chain, e]), f"+{e}") for e in LAW_EFFECTS if e not in chain]
    own = _law(base)
    for b in (n.removeprefix("impact-") for n in law_names()):
        other = _law(b)
        # a switch keeps the geometry (elastic part) and the count of parameters: it
        # changes the exponent or the kind of damping, as the catalog expresses it
        if b != base and other.elastic == own.elastic and len(other.varying) == len(own.varying):
            specs.append(("+".join([b, *chain]), f"switch to {b}"))
    catalog = _catalog()
    out = []
    for spec, added in specs:
        try:
            law = _law(spec)
        except ModelError:          # the effect does not apply (damping on a damped law)
            continue
        sig = _signature(law)
        if sig in catalog:          # as the catalog names it: MS+damping is VG, HZ+damping HC
            spec = catalog[sig]
            law = _law(spec)
        if sig not in seen:
            seen.add(sig)
            out.append((spec, law, added))
    return out


# -- the batched fit -------------------------------------------------------------------
def _prune(owner: np.ndarray):
    """The screen of :func:`batched_lm.solve` over all participants' starts: once the
    starts have run :data:`PRUNE_AFTER` iterations, a start whose sum of squares exceeds
    :data:`PRUNE_RATIO` times its participant's best stops (its starts compete)."""
    done = [False]

    def screen(st: batched_lm.Starts) -> dict:
        if done[0] or st.nit.max() < PRUNE_AFTER:
            return {}
        done[0] = True
        best = np.full(owner.max() + 1, np.inf)
        np.minimum.at(best, owner, st.ssr)
        return {i: "pruned" for i in np.flatnonzero(st.running)
                if st.ssr[i] > PRUNE_RATIO * best[owner[i]]}
    return screen


def _trial_nuisance(cohort: ImpactPanel, values: Sequence[Mapping], trials=None,
                    owner=None) -> tuple[np.ndarray, ...]:
    """Per participant (rows; or per start, with ``trials`` its count of trials) and trial
    (columns, padded to the most trials): offsets, speeds and the weights of the trials
    in the mean curve (0 for padding)."""
    nb = cohort.nuisance()
    T = cohort.n_trials if trials is None else np.asarray(trials)
    Tm = int(cohort.n_trials.max())
    owners = owner if owner is not None else range(len(values))
    guess = [np.resize(offset_guess(cohort.refs[o]), Tm) for o in owners]
    off = np.full((len(values), Tm), nb["offset_s"][0])
    spd = np.full((len(values), Tm), nb["speed_ms"][0])
    wts = np.zeros((len(values), Tm))
    for i, v in enumerate(values):
        t = T[i]
        off[i, :t] = np.broadcast_to(v["offset_s"], (t,)) if "offset_s" in v else guess[i][:t]
        spd[i, :t] = np.broadcast_to(v.get("speed_ms", nb["speed_ms"][0]), (t,))
        wts[i, :t] = 1.0 / t
    return off, spd, wts


def fit_batch(law: ContactLaw, cohort: ImpactPanel, starts: Sequence[Sequence[Mapping[str, float]]],
              substeps: int = SEARCH_SUBSTEPS) -> list[dict]:
    """Fit ``law``'s varying parameters to every participant's mean curve, from several starts.

    The model of a mean curve is the mean of its trials' curves, each with its own
    contact-time offset and impact speed (the nuisance): ``p + 2 T`` parameters a start
    (T trials; columns of a participant with fewer trials than the most are idle). A
    trial's curve is simulated again only when its law values or its own nuisance
    changed: the Jacobian column of one trial's offset costs one curve, not T.

    Parameters
    ----------
    law : ContactLaw
    cohort : ImpactPanel
    starts : per participant, a list of full parameter dicts (SI) to start from; fixed
        parameters (n of MS, R of VO) are taken from them, and the nuisance
        (``offset_s``, ``speed_ms``: a number or one per trial) where given (else nominal).
    substeps : RK4 steps per sample.

    Returns
    -------
    Per participant, the values of the best start's fit (least Err_RMSE), the fitted
    nuisance ``offset_s`` and ``speed_ms`` (lists, one per trial) included.
    """
    names = law.varying
    if not names:
        raise FitError(f"law {law.name}: no parameter varies; nothing to fit")
    nb = cohort.nuisance()
    T = cohort.n_trials
    Tm = int(T.max())
    p = len(names)
    lower = np.array([law.parameters[n].bounds[0] for n in names]
                     + [nb["offset_s"][1]] * Tm + [nb["speed_ms"][1]] * Tm)
    upper = np.array([law.parameters[n].bounds[1] for n in names]
                     + [nb["offset_s"][2]] * Tm + [nb["speed_ms"][2]] * Tm)
    owner = np.array([i for i, ss in enumerate(starts) for _ in ss])
    rows = [dict(s) for ss in starts for s in ss]
    off0, spd0, _ = _trial_nuisance(cohort, rows, T[owner], owner)
    nz0 = np.hstack([off0, spd0])
    fixed = {n: np.array([r[n] for r in rows], dtype=float) for n in law.parameters if n not in names}
    X0 = np.clip(np.hstack([np.array([[r[n] for n in names] for r in rows], dtype=float), nz0]), lower, upper)
    width = max(ref.window.stop for ref in cohort.refs)
    REF = np.zeros((len(cohort.refs), width))
    MASK = np.zeros_like(REF)
    for i, ref in enumerate(cohort.refs):
        w = ref.window
        REF[i, :w.stop] = ref.mean[w]
        MASK[i, :w.stop] = rmse_scale(ref.mean[w])
    masses = cohort.masses_kg
    sc = Scaler(lower, upper, X0[0])
    cache: dict[tuple[int, int], tuple[tuple, np.ndarray]] = {}      # (start, trial) -> (key, curve)

    def resid(U, units):
        X = sc.to_x(U)
        once = len(set(units.tolist())) == len(units)     # trial points (else Jacobian neighbours)
        model = np.zeros((len(units), width))
        need = []
        for r, u in enumerate(units):
            theta = X[r, :p].tobytes()
            t_own = T[owner[u]]
            for j in range(t_own):
                key = (theta, X[r, p + j], X[r, p + Tm + j])
                hit = cache.get((u, j))
                if hit is not None and hit[0] == key:
                    model[r] += hit[1] / t_own
                else:
                    need.append((r, j, key))
        if need:
            rr = np.array([q[0] for q in need])
            jj = np.array([q[1] for q in need])
            uu = units[rr]
            vals = {n: v[uu] for n, v in fixed.items()}
            vals.update({n: X[rr, k] for k, n in enumerate(names)})
            f = simulate_reference(law, cohort.refs[0], masses[owner[uu]], vals, substeps=substeps,
                                   n_samples=width, offset_s=X[rr, p + jj], speed_ms=X[rr, p + Tm + jj])
            for (r, j, key), fr, u in zip(need, f, uu):
                model[r] += fr / T[owner[u]]
                if once:
                    cache[(int(u), j)] = (key, fr)
        own = owner[units]
        return (model - REF[own]) * MASK[own]

    st = batched_lm.solve(resid, sc.to_u(X0), max_iter=MAXITER, ftol=FTOL, xtol=1e-12,
                          gtol=1e-12, h=DIFF_STEP, screen=_prune(owner))
    cost = st.ssr
    X = sc.to_x(st.u)
    out = []
    for i in range(len(cohort.refs)):
        units = np.flatnonzero(owner == i)
        best = units[int(np.argmin(cost[units]))]
        t = T[i]
        out.append({**rows[best], **{n: float(X[best, j]) for j, n in enumerate(names)},
                    "offset_s": [float(x) for x in X[best, p:p + t]],
                    "speed_ms": [float(x) for x in X[best, p + Tm:p + Tm + t]]})
    return out


def _evaluate(spec: str, law: ContactLaw, added: str, like: str, cohort: ImpactPanel,
              values: list[dict]) -> Rung:
    """The five errors and BIC of ``law`` at per-participant values and per-trial nuisance
    (4 substeps; each mean curve simulated on to its own first minimum)."""
    n_max = max(len(ref.mean) for ref in cohort.refs)
    vals = {n: np.array([v[n] for v in values]) for n in law.parameters}
    off, spd, wts = _trial_nuisance(cohort, values)
    sim, reached = simulate_own_window(law, cohort.refs[0], cohort.masses_kg, vals, n_samples=n_max,
                                       offset_s=off, speed_ms=spd, weights=wts)
    errors, ssrs, bic = [], [], 0.0
    for i, ref in enumerate(cohort.refs):
        errors.append(impact_errors(ref, sim.force[i]))
        w = ref.window
        n = w.stop
        ssr = float(np.sum((sim.force[i, w] - ref.mean[w]) ** 2))
        ssrs.append(ssr)
        p = len(law.varying) + len(NUISANCE) * int(cohort.n_trials[i])
        bic += n * math.log(max(ssr, 1e-300) / n) + p * math.log(n)
    notes = []
    if not reached.all():
        who = ", ".join(cohort.ids[i] for i in np.flatnonzero(~reached))
        notes.append(f"Err_imp undefined for {who}: the simulated force has no first minimum after "
                     f"its peak within {HORIZON_CAP_S:g} s of contact; the mean is over the others")
    law_values = [{n: v[n] for n in v if n not in NUISANCE} for v in values]
    nuisance = [{"offset_s": [float(x) for x in off[i, :t]], "speed_ms": [float(x) for x in spd[i, :t]]}
                for i, t in enumerate(cohort.n_trials)]
    return Rung(spec, law, added, like, law_values, errors, sim.delta.max(axis=1), float(bic),
                nuisance, np.array(ssrs), notes)


def _equivalent(law: ContactLaw, current: Rung, i: int, table2: Mapping[str, float]) -> dict[str, float] | None:
    """The point of ``law`` that reproduces the current fit of participant ``i`` exactly
    (values and nuisance), or None if ``law`` does not contain the current law (a switch
    of exponent or damping, a fixed parameter of another value, a value out of bounds).

    Parameters the current law has keep their values (a fixed exponent becomes the
    varying one's value); an added damping is 0; an added second phase has stiffness 0
    (its depth then does not matter: a fraction of the current peak deflection).
    """
    cur_law, cur = current.law, current.values[i]
    if (law.elastic != cur_law.elastic or (cur_law.two_phase and not law.two_phase)
            or cur_law.damping not in ("none", law.damping)):
        return None
    out = {}
    for name, p in law.parameters.items():
        if name in cur_law.parameters and (name not in ("a", "b") or cur_law.damping != "none"):
            v = float(cur[name])
        elif name in ("a", "b", "k2"):
            v = 0.0
        elif name == "d2":
            v = float(np.clip(D2_FRACTIONS[0] * current.peak_deflection_m[i], *p.bounds))
        else:
            return None
        if (not p.vary and v != table2[name]) or not p.bounds[0] <= v <= p.bounds[1]:
            return None
        out[name] = v
    return {**out, **current.nuisance[i]}


def _starts(law: ContactLaw, current: Rung | None, i: int, who: Participant) -> list[dict[str, float]]:
    """Start values of ``law`` for participant ``i``: Table 2's, the current fit's where a
    parameter means the same, and a grid for every parameter new to the law; first of
    all, where ``law`` contains the current law, the point reproducing the current fit
    (:func:`_equivalent`). Every start carries the current fit's nuisance."""
    table2 = participant_values(law, who)
    if current is None:
        return [table2]
    cur_law, cur = current.law, current.values[i]
    nuisance = current.nuisance[i] if current.nuisance else {}
    # carried over: parameters both laws fit, in the same units (fixed ones are the law's own)
    same = {n for n in law.varying if n in cur_law.varying
            and law.parameters[n].units == cur_law.parameters[n].units}
    d_ref = float(current.peak_deflection_m[i])
    f_ref = float(cur_law.force(d_ref, 0.0, cur))            # static force at the peak deflection
    new_exponent = "n" in law.varying and "n" not in same
    exponents = (None,)
    if new_exponent:        # the current law's own exponent first, then the grid
        exponents = tuple(dict.fromkeys(([float(cur["n"])] if "n" in cur else []) + list(EXPONENTS)))
    eq = _equivalent(law, current, i, table2) if current.nuisance else None
    out = [eq] if eq is not None else []
    for n in exponents:
        base = {**table2, **{k: cur[k] for k in same}, **nuisance}
        if n is not None:
            base["n"] = n
        exponent_kept = law.elastic == cur_law.elastic and base.get("n") == cur.get("n")
        if not ("k" in same and exponent_kept):     # match the static force at the peak deflection
            probe = {**base, "k": 1.0, **({"k2": 0.0} if law.two_phase else {})}
            unit_force = float(law.force(d_ref, 0.0, probe))
            if unit_force > 0 and f_ref > 0:
                base["k"] = f_ref / unit_force
        grids = []
        for name in law.varying:
            if name in same or name in ("k", "n"):
                continue
            if name == "b":
                grids.append([("b", b) for b in VISCOUS_B_NS_M])
            elif name == "a":
                scale = base["k"] if law.damping == "hunt_crossley" else 1.0
                grids.append([("a", alpha * scale) for alpha in DAMPING_ALPHA_S_M])
            elif name == "d2":
                grids.append([("d2", f * d_ref) for f in D2_FRACTIONS])
            elif name == "k2":
                grids.append([("k2", f * base["k"]) for f in K2_FACTORS])
        for combo in itertools.product(*grids):
            out.append({**base, **dict(combo)})
    return out


def fit_candidate(spec: str, law: ContactLaw, added: str, like: str, cohort: ImpactPanel,
                  current: Rung | None) -> Rung:
    """Fit one candidate to every participant (starts from ``current``) and evaluate it.

    A candidate containing ``current`` (:func:`_equivalent`) ends with an SSR no higher
    than ``current``'s for every participant: where the evaluation finds it higher (the
    fit searches with fewer RK4 substeps than it reports), the current-equivalent point
    is kept; should even that be higher, a FitError says so (it cannot be, up to
    rounding, :data:`NESTED_RTOL`).
    """
    starts = [_starts(law, current, i, who) for i, who in enumerate(cohort.people)]
    rung = _evaluate(spec, law, added, like, cohort, fit_batch(law, cohort, starts))
    if current is None or not current.nuisance:
        return rung
    eqs = [_equivalent(law, current, i, participant_values(law, who)) for i, who in enumerate(cohort.people)]
    worse = [i for i, eq in enumerate(eqs) if eq is not None and rung.ssr[i] > current.ssr[i] * (1 + NESTED_RTOL)]
    if not worse:
        return rung
    values = [eqs[i] if i in worse else {**rung.values[i], **rung.nuisance[i]} for i in range(len(eqs))]
    rung = _evaluate(spec, law, added, like, cohort, values)
    still = [cohort.ids[i] for i in worse if rung.ssr[i] > current.ssr[i] * (1 + NESTED_RTOL)]
    if still:
        raise FitError(f"{spec}: the point reproducing {current.spec} does not reproduce it for "
                       f"{', '.join(still)} (SSR above the parent's); a law or effect is not nested as assumed")
    rung.notes.append(f"kept the {current.spec}-equivalent point for {', '.join(cohort.ids[i] for i in worse)} "
                      f"(the fit ended above it)")
    return rung


def _better(cand: Rung, current: Rung) -> bool:
    return (cand.bic - current.bic < SIGNIFICANT_DBIC
            and cand.mean("Err_RMSE") < current.mean("Err_RMSE"))


def search(cohort: ImpactPanel, start: str, max_rungs: int = MAX_RUNGS,
           progress: Callable[[int, int, int, str], None] | None = None) -> list[Step]:
    """The ladder from ``start``: one :class:`Step` per rung tried (the last may choose nothing).

    ``progress(rung, i, n, spec)`` is called before each candidate is fitted.
    """
    catalog = _catalog()
    law = _law(start)
    current = fit_candidate(start, law, "start", catalog.get(_signature(law), ""), cohort, None)
    seen = {_signature(law)}
    steps = []
    for rung in range(1, max_rungs + 1):
        cands = _candidates(current.spec, seen)
        if not cands:
            if not steps:           # nothing to try: the ladder is the start alone
                steps.append(Step(current))
            break
        step = Step(current)
        for i, (spec, law, added) in enumerate(cands):
            if progress:
                progress(rung, i, len(cands), spec)
            step.candidates.append(fit_candidate(spec, law, added, catalog.get(_signature(law), ""),
                                                 cohort, current))
        step.candidates.sort(key=lambda c: c.bic)
        steps.append(step)
        best = step.candidates[0] if step.candidates else None
        if best is None or not _better(best, current):
            break
        step.chosen = current = best
    return steps


# -- the result as JSON ------------------------------------------------------------------
def ladder(steps: Sequence[Step]) -> list[Rung]:
    """The rungs: the start, then each chosen candidate."""
    if not steps:
        return []
    return [steps[0].current] + [s.chosen for s in steps if s.chosen is not None]


def as_json(steps: Sequence[Step], cohort: ImpactPanel, start: str) -> dict:
    rungs = ladder(steps)
    out_rungs = [r.as_json(rungs[k - 1].bic if k else None) for k, r in enumerate(rungs)]
    tried = [{"rung": k, "from": s.current.spec,
              "candidates": [{**c.as_json(s.current.bic), "chosen": c is s.chosen} for c in s.candidates]}
             for k, s in enumerate(steps, 1)]
    first = steps[0] if steps else None
    suggestions = []
    if first is not None:
        before = first.current.mean("Err_RMSE")
        for c in first.candidates:
            after = c.mean("Err_RMSE")
            suggestions.append({"law": c.spec, "added": c.added, "like": c.like, "value_before": before,
                                "value_after": after, "reduction": 1.0 - after / before if before > 0 else 0.0,
                                "delta_bic": c.bic - first.current.bic, "significant": _better(c, first.current)})
    return {"kind": "impact", "start": start, "participants": list(cohort.ids),
            "baseline": {"law": start, "objective": "Err_RMSE", "value": rungs[0].mean("Err_RMSE") if rungs else None},
            "ladder": out_rungs, "steps": tried, "suggestions": suggestions,
            "best": rungs[-1].spec if rungs else start}


