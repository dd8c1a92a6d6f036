"""Run one fit and collect everything a report needs: a FitResult.

Stage code, no files: measurements and a model in, a FitResult out. ``pipeline.fit``
reads the store and the config and writes the results.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ..config import DEFAULT_OPTIMIZER
from ..errors import FitError
from ..jsonable import finite
from ..spectral.frf import FRF, frfs_from_tree
from . import metrics, optimizers
from .problem import FitProblem, Measured
from .verdict import Verdict, independent_fraction, verdict


@dataclass(frozen=True)
class FitResult:
    """One fitted unit (a session, a magnitude's mean, or all sessions jointly).

    ``params`` maps every model parameter to a record with value, lo, hi, units, vary,
    at_bound, at_initial and stderr (NaN where unknown); ``corr`` is the correlation
    matrix of the varying parameters (``corr_names``); ``gof[quantity][session]`` holds
    epsilon, QE, eps_a, RE_avg and FVAL; ``model_frf[session][quantity]`` the model's
    response on the measurement's frequencies; ``verdict`` whether it can be believed
    (:mod:`.verdict`; None for a fit stored before verdicts).
    """

    model: str
    unit: str
    sessions: tuple[str, ...]
    objective: str
    optimizer: str
    seed: int
    value: float
    params: dict[str, dict]
    corr_names: tuple[str, ...]
    corr: np.ndarray | None
    gof: dict[str, dict[str, dict[str, float]]]
    model_frf: dict[str, dict[str, FRF]]
    trace: np.ndarray
    nfev: int
    n_points: int               # residuals (real numbers) in the objective
    aic: float
    bic: float
    wall_s: float
    effects: tuple[dict, ...] = ()
    options: dict = field(default_factory=dict)
    message: str = ""
    verdict: Verdict | None = None


def information_criteria(residuals: np.ndarray, n_vary: int, fraction: float = 1.0
                         ) -> tuple[float, float]:
    """AIC and BIC of a least-squares fit with Gaussian errors (lmfit's definitions),
    counting independent residuals.

    ``AIC = N' ln(SSR/N) + 2 p``, ``BIC = N' ln(SSR/N) + p ln N'``; N residuals of which
    N' = ``fraction`` N are independent (adjacent Welch lines are correlated:
    :func:`.verdict.independent_fraction`), p varying parameters. Only differences
    between fits of the same data mean anything.
    """
    n = residuals.size
    n_eff = fraction * n
    ssr = max(float(residuals @ residuals), np.finfo(float).tiny * n)
    chi = n_eff * np.log(ssr / n)
    return chi + 2 * n_vary, chi + n_vary * np.log(n_eff)


def run_fit(problem: FitProblem, *, optimizer: str, options: dict, seed: int,
            rng: np.random.Generator, unit: str, effects: tuple = (),
            compare_default: bool = False) -> FitResult:
    """Minimise the problem, then compute the parameter table, GoF and model FRFs.

    ``compare_default``: a fit by another optimizer than the default is also made by the
    default (its own stream, spawned from ``rng``), and the verdict says whether that
    reaches a lower objective; the fit itself is kept as the optimizer made it.
    """
    t0 = time.perf_counter()
    result = optimizers.minimize(optimizer, problem, rng, **options)
    wall = time.perf_counter() - t0
    compared = None
    if compare_default and optimizer != DEFAULT_OPTIMIZER:
        default = optimizers.minimize(DEFAULT_OPTIMIZER, problem, rng.spawn(1)[0])
        compared = (float(result.fun), float(default.fun))
    x = np.asarray(result.x, dtype=float)
    if not np.all(np.isfinite(x)):
        raise FitError(f"{problem.model.name}, {unit}: the optimiser returned non-finite "
                       "parameters; check the bounds and the data")
    table = metrics.parameter_table(problem, x)
    stderr = table["stderr"]
    vary_index = {n: i for i, n in enumerate(table["names"])}
    params = {}
    full = problem.parameters.full(x)
    for name, p in problem.parameters.items():
        i = vary_index.get(name)
        params[name] = {
            "value": full[name], "lo": p.lo, "hi": p.hi, "units": p.units, "vary": p.vary,
            "initial": p.value,
            "at_bound": bool(table["at_bound"][i]) if i is not None else False,
            "at_initial": bool(table["at_initial"][i]) if i is not None else False,
            "stderr": float(stderr[i]) if (i is not None and stderr is not None) else float("nan"),
        }
    responses = problem.responses(x[None, :])
    gof: dict[str, dict[str, dict[str, float]]] = {}
    model_frf: dict[str, dict[str, FRF]] = {}
    for m, target, H in zip(problem.measured, problem.targets, responses):
        gof.setdefault(m.quantity, {})[m.session] = metrics.goodness_of_fit(
            m.frf.H, H[0], m.frf.freq_hz, problem.objective_name, target.weights,
            **problem.objective_options)
        model_frf.setdefault(m.session, {})[m.quantity] = FRF(m.frf.freq_hz, H[0], m.frf.units)
    r = np.asarray(problem.residuals(x[None, :]), dtype=float).ravel()
    aic, bic = information_criteria(r, len(problem.names), independent_fraction(problem))
    return FitResult(
        model=problem.model.name, unit=unit,
        sessions=tuple(dict.fromkeys(m.session for m in problem.measured)),
        objective=problem.objective_name, optimizer=optimizer, seed=seed,
        value=float(result.fun), params=params, corr_names=tuple(table["names"]),
        corr=table["corr"], gof=gof, model_frf=model_frf,
        trace=np.asarray(result.trace, dtype=float), nfev=int(result.nfev), n_points=r.size,
        aic=float(aic), bic=float(bic), wall_s=wall, effects=tuple(effects),
        options={k: (np.asarray(v).tolist() if isinstance(v, np.ndarray) else v)
                 for k, v in options.items()},
        message=str(result.message), verdict=verdict(problem, x, result.extra, compared))


def mean_frf(frfs: list[FRF], where: str) -> FRF:
    """The mean of several sessions' FRFs (the y study's "mean" approach).

    Complex mean of H; the random error of the mean is sqrt(sum e_i^2) / n (independent
    sessions); coherence is the mean coherence; n_avg the total; the independent fraction
    of lines the first session's (every session is estimated with the same settings).
    """
    freq = frfs[0].freq_hz
    for f in frfs[1:]:
        if f.freq_hz.shape != freq.shape or not np.allclose(f.freq_hz, freq):
            raise FitError(f"{where}: sessions have different frequency grids; estimate them "
                           "with the same segment length and band")
    n = len(frfs)
    H = np.mean([f.H for f in frfs], axis=0)
    coh = np.mean([f.coherence for f in frfs], axis=0) if frfs[0].coherence is not None else None
    err = (np.sqrt(np.sum([f.random_error ** 2 for f in frfs], axis=0)) / n
           if frfs[0].random_error is not None else None)
    n_avg = sum(f.n_avg or 0 for f in frfs) or None
    psd = (np.mean([f.input_psd for f in frfs], axis=0)
           if all(f.input_psd is not None for f in frfs) else None)
    return FRF(freq, H, frfs[0].units, coh, err, n_avg, psd, frfs[0].independent_fraction)


def fit_units(per: str, sessions, spectra: dict[str, dict[str, FRF]], targets) -> list[tuple[str, list]]:
    """Group the measurements into fit units.

    Parameters
    ----------
    per : "session" (one unit per session), "mean" (per magnitude, the mean FRF across
        the sessions at that magnitude) or "joint" (one unit over all sessions).
    sessions : the config's SessionSpecs (id, magnitude).
    spectra : {session: {quantity: FRF}} from the store.
    targets : [(quantity, output)] with the model output already resolved.

    Returns
    -------
    [(unit id, [Measured, ...])]
    """
    def measured(sid, frfs):
        return [Measured(sid, q, out, frfs[q]) for q, out in targets]

    for s in sessions:
        missing = [q for q, _ in targets if q not in spectra.get(s.id, {})]
        if missing:
            raise FitError(f"session '{s.id}' has no spectra for {', '.join(missing)} in the "
                           "store; run 'seatfit estimate' again")
    if per == "session":
        return [(s.id, measured(s.id, spectra[s.id])) for s in sessions]
    if per == "joint":
        return [("joint", [m for s in sessions for m in measured(s.id, spectra[s.id])])]
    if per == "mean":
        groups: dict[str, list] = {}
        for s in sessions:
            key = "all" if s.magnitude is None else f"{s.magnitude:g}"
            groups.setdefault(key, []).append(s.id)
        units = []
        for mag, ids in groups.items():
            uid = f"mean-{mag}"
            frfs = {q: mean_frf([spectra[i][q] for i in ids], f"fit.per: mean ({uid})")
                    for q, _ in targets}
            units.append((uid, measured(uid, frfs)))
        return units
    raise FitError(f"fit.per: '{per}' is not one of session, mean, joint")


def result_tree(r: FitResult, fit_id: str) -> dict:
    """A FitResult as stored under /fits/<fit_id> (DESIGN.md section 5)."""
    names = list(r.params)
    col = lambda key: [r.params[n][key] for n in names]  # noqa: E731
    return {
        "_attrs": {"fit_id": fit_id, "model": r.model, "unit": r.unit,
                   "sessions": list(r.sessions), "objective": r.objective,
                   "optimizer": r.optimizer, "seed": r.seed, "value": r.value,
                   "nfev": r.nfev, "n_points": r.n_points, "aic": r.aic, "bic": r.bic,
                   "wall_s": r.wall_s, "effects": list(r.effects), "options": r.options,
                   "message": r.message,
                   **({} if r.verdict is None else {k: v for k, v in r.verdict.as_dict().items()
                                                    if k != "line"})},
        "params": {"name": np.array(names), "value": col("value"), "lo": col("lo"),
                   "hi": col("hi"), "units": np.array(col("units")), "vary": col("vary"),
                   "initial": col("initial"), "at_bound": col("at_bound"),
                   "at_initial": col("at_initial"), "stderr": col("stderr")},
        "correlation": None if r.corr is None else {"names": np.array(r.corr_names),
                                                    "matrix": r.corr},
        "gof": {q: {s: {"_attrs": g} for s, g in by_s.items()} for q, by_s in r.gof.items()},
        "model_frf": {s: {q: f.to_tree() for q, f in by_q.items()}
                      for s, by_q in r.model_frf.items()},
        "trace": r.trace,
    }


def summary(r: FitResult, fit_id: str) -> dict:
    """The JSON object `seatfit fit --json` prints for one fit."""
    return {
        "fit_id": fit_id, "model": r.model, "unit": r.unit, "effects": list(r.effects),
        "objective": {"name": r.objective, "value": r.value},
        "params": {n: {"value": p["value"], "stderr": finite(p["stderr"]), "lo": p["lo"],
                       "hi": p["hi"], "units": p["units"], "at_bound": p["at_bound"],
                       "at_initial": p["at_initial"], "vary": p["vary"]} for n, p in r.params.items()},
        "gof": r.gof, "aic": r.aic, "bic": r.bic, "nfev": r.nfev, "wall_s": r.wall_s,
        "optimizer": r.optimizer, "message": r.message,
        "verdict": None if r.verdict is None else {
            k: (finite(v) if isinstance(v, float) else v) for k, v in r.verdict.as_dict().items()},
    }


def result_from_tree(tree: dict) -> FitResult:
    """A stored /fits/<fit_id> tree back as a FitResult (model FRFs as FRF)."""
    import json

    a = tree["_attrs"]
    p = tree["params"]
    names = [str(n) for n in p["name"]]
    params = {n: {"value": float(p["value"][i]), "lo": float(p["lo"][i]),
                  "hi": float(p["hi"][i]), "units": str(p["units"][i]),
                  "vary": bool(p["vary"][i]), "initial": float(p["initial"][i]),
                  "at_bound": bool(p["at_bound"][i]), "at_initial": bool(p["at_initial"][i]),
                  "stderr": float(p["stderr"][i])} for i, n in enumerate(names)}
    corr = tree.get("correlation")
    gof = {q: {s: {k: float(v) for k, v in g["_attrs"].items()}
               for s, g in by_s.items() if s != "_attrs"}
           for q, by_s in tree["gof"].items() if q != "_attrs"}
    model_frf = frfs_from_tree(tree["model_frf"])
    load = lambda key: json.loads(a[key]) if isinstance(a[key], str) else list(a[key])  # noqa: E731
    return FitResult(
        model=str(a["model"]), unit=str(a["unit"]), sessions=tuple(load("sessions")),
        objective=str(a["objective"]), optimizer=str(a["optimizer"]), seed=int(a["seed"]),
        value=float(a["value"]), params=params,
        corr_names=tuple(str(n) for n in corr["names"]) if corr else (),
        corr=np.asarray(corr["matrix"]) if corr else None, gof=gof, model_frf=model_frf,
        trace=np.asarray(tree["trace"]), nfev=int(a["nfev"]), n_points=int(a["n_points"]),
        aic=float(a["aic"]), bic=float(a["bic"]), wall_s=float(a["wall_s"]),
        effects=tuple(load("effects")), options=json.loads(a["options"]),
        message=str(a["message"]), verdict=Verdict.from_attrs(a))
