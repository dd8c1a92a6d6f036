"""The free-fall simulation: the study's drop (`G_STUDY`, `DROP_HEIGHT_M`,
`impact_speed`) and `simulate`, contact by fixed-step RK4 for many parameter sets at
once, sampled into an `ImpactSimulation`."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from seatfit.errors import ModelError

from .laws import ContactLaw, force_function

G_STUDY = 9.81          # m/s^2, the study's gravity
DROP_HEIGHT_M = 0.05    # m, soft tissue over the hip 5 cm above the plate


def impact_speed(drop_height_m: float = DROP_HEIGHT_M, g: float = G_STUDY) -> float:
    """Speed (m/s) at first contact after free fall from rest through ``drop_height_m``."""
    return math.sqrt(2.0 * g * drop_height_m)


@dataclass(frozen=True)
class ImpactSimulation:
    """Simulated contact, sampled at ``t_s`` (s after first contact).

    ``force``, ``delta`` (m) and ``rate`` (m/s) have shape (n_sets, n_t); ``t_end_s``
    (n_sets,) is when δ returned to 0 (NaN if still in contact at the end) and
    ``rebound_speed`` (m/s, upward) the speed then. ``t_s`` is (n_t,), or (n_sets, n_t)
    when the sets start at different times; ``impact_speed`` a float, or (n_sets,) when
    the sets' contact speeds differ.
    """

    t_s: np.ndarray
    force: np.ndarray
    delta: np.ndarray
    rate: np.ndarray
    t_end_s: np.ndarray
    rebound_speed: np.ndarray
    impact_speed: float | np.ndarray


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
    t0_s : float or ndarray (n_sets,)
        First output time after contact, ``0 <= t0_s < 1/fs`` (one per set, or one for all).
    substeps : int
        RK4 steps per output sample.
    drop_height_m, g : float
        Fall height (m) and gravity (m/s²).
    impact_speed_ms : float or ndarray (n_sets,), optional
        Contact speed instead of ``sqrt(2 g h)`` (one per set, or one for all).
    """
    if not (fs > 0 and duration_s > 0):
        raise ModelError(f"simulate: {fs=} and {duration_s=} must be > 0")
    t0 = np.atleast_1d(np.asarray(t0_s, dtype=float)).reshape(-1)
    if not (np.all(t0 >= 0.0) and np.all(t0 < 1.0 / fs)):
        raise ModelError(f"simulate: t0_s={t0_s} must lie in [0, 1/fs)")
    if int(substeps) < 1:
        raise ModelError(f"simulate: {substeps=} must be >= 1")
    m_arr = np.atleast_1d(np.asarray(mass_kg, dtype=float)).reshape(-1)
    v_arr = np.atleast_1d(np.asarray(impact_speed(drop_height_m, g) if impact_speed_ms is None
                                     else impact_speed_ms, dtype=float)).reshape(-1)
    sizes = {a.size for a in (m_arr, t0, v_arr)} - {1}
    if len(sizes) > 1:
        raise ModelError(f"simulate: mass_kg, t0_s and impact_speed_ms have different lengths {sorted(sizes)}")
    vals, n = _broadcast_values(law, values, sizes.pop() if sizes else None)
    m, t0, v0 = (np.broadcast_to(a, (n,)) if a.size == 1 else a for a in (m_arr, t0, v_arr))
    if (m <= 0).any():
        raise ModelError("simulate: effective mass must be > 0")
    n_out = int(math.floor(duration_s * fs + 1e-9)) + 1
    h = 1.0 / (fs * substeps)

    d = np.zeros(n)
    v = np.array(v0, dtype=float)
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
        ended = (dn <= 0.0) & ~done & (hh > 0)       # a step of length 0 stays at contact
        if ended.any():
            frac = dd[ended] / (dd[ended] - dn[ended])
            t_end[ended] = (np.broadcast_to(t_now, dd.shape)[ended]
                            + frac * np.broadcast_to(hh, dd.shape)[ended])
            v_end[ended] = -(vv[ended] + frac * (vn[ended] - vv[ended]))
            done[ended] = True
        if done.any():
            dn = np.where(done, 0.0, dn)
            vn = np.where(done, 0.0, vn)
        return dn, vn

    t = np.zeros(n)
    if (t0 > 0).any():
        hh = t0 / substeps
        for _ in range(substeps):
            d, v = step(d, v, hh, t)
            t = t + hh
    for i in range(n_out):
        if i > 0:
            for _ in range(substeps):
                d, v = step(d, v, h, t)
                t += h
        D[:, i], V[:, i] = d, v
        F[:, i] = np.where(done, 0.0, force(d, v))
    t_out = (t0[:, None] if np.ptp(t0) > 0 else t0[0]) + np.arange(n_out) / fs
    return ImpactSimulation(t_out, F, D, V, t_end, v_end, v0 if np.ptp(v0) > 0 else float(v0[0]))
