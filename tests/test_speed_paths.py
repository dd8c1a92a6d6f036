"""The fast paths of issue 7's speed work against their reference paths.

* FitProblem: one model evaluation on the union of the targets' grids against one per
  grid (``PerGridProblem``, benchmarks/outcomes.py), on the eight-quantity
  vertical-8dof-localised problem.
* Box's Complex method: several trial points per call against one at a time (the same
  vertices, so the same result).
* DiscreteLTI: a response to a subset of the inputs against the full input matrix with
  zero rows, on the modal and the Schur paths.
* Anderson mixing of the relaxation: its ring-buffered step against the textbook formula
  from the whole history (Walker & Ni 2011, type II), and the relaxation at its default
  tolerance against the same fixed point taken to 1e-13.
* The per-call paths (issue 7's overhead work): model assembly from index plans made once
  per structure, frequency responses from an evaluator checked once, objectives prepared
  once per problem -- against the symbolic kinematics evaluated by sympy, a per-frequency
  ``numpy.linalg.solve``, hand-assembled chain matrices and the objectives' formulas.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg
import sympy as sp

from seatfit.errors import FitError
from seatfit.fit import objectives
from seatfit.fit.optimizers import complex_box
from seatfit.fit.problem import FitProblem, Measured, parameter_set
from seatfit.models.mechanism import _Derivation, build
from seatfit.simulate.response import _Anderson
from seatfit.simulate.state_space import DiscreteLTI
from seatfit.spectral.frf import FRF

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from outcomes import PerGridProblem  # noqa: E402

from test_8dof_recovery import F_CROSS, F_VERTICAL, TABLE2, TRUTH


@pytest.fixture(scope="module")
def eight_quantities():
    """The 8-DOF problem with all 24 parameters free, both ways of evaluating it."""
    model = build("vertical-8dof-localised")
    measured = []
    for o in model.output_names:
        f = F_VERTICAL if o.startswith("AMzz") else F_CROSS
        measured.append(Measured("synthetic", o, o,
                                 FRF(f, model.frf(f, TRUTH, outputs=[o])[o], "kg")))
    ps = parameter_set(model, bounds={n: (v / 8, v * 8) for n, v in TABLE2.items()})
    union = FitProblem(model, ps, measured, "modphase")
    per_grid = PerGridProblem(model, ps, measured, "modphase")
    return union, per_grid


def test_union_grid_is_one_evaluation(eight_quantities):
    union, per_grid = eight_quantities
    assert len(union._groups) == 1 and len(per_grid._groups) == 2
    freq, members = union._groups[0]
    assert np.array_equal(freq, F_VERTICAL)          # the cross-axis grid lies inside it


def test_union_grid_objective_equals_per_grid(eight_quantities):
    union, per_grid = eight_quantities
    rng = np.random.default_rng(3)
    X = union.x0 * rng.uniform(0.5, 2.0, (12, union.x0.size))
    for a, b in zip(union.responses(X), per_grid.responses(X)):
        assert a.shape == b.shape
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=0)
    np.testing.assert_allclose(union.objective(X), per_grid.objective(X), rtol=1e-12, atol=0)
    np.testing.assert_allclose(union.residuals(X), per_grid.residuals(X), rtol=1e-12,
                               atol=1e-12 * np.abs(per_grid.residuals(X)).max())
    one = union.x0[None, :]
    np.testing.assert_allclose(union.objective(one), per_grid.objective(one), rtol=1e-12)


def test_complex_trials_per_call_keeps_the_path(eight_quantities):
    union, _ = eight_quantities
    runs = {k: complex_box.minimize(union, np.random.default_rng(1), maxiter=60,
                                    max_recentre=0, trials_per_call=k) for k in (1, 2, 4)}
    for k in (2, 4):
        np.testing.assert_allclose(runs[k].x, runs[1].x, rtol=1e-12)
        np.testing.assert_allclose(runs[k].trace, runs[1].trace, rtol=1e-12)
        assert runs[k].nit == runs[1].nit


def _random_lti(seed, n=6, m=5):
    rng = np.random.default_rng(seed)
    a = rng.standard_normal((n, n))
    a -= (np.max(np.linalg.eigvals(a).real) + 1.0) * np.eye(n)       # stable
    return a, rng.standard_normal((n, m)), rng.standard_normal((m, 300)), rng


@pytest.mark.parametrize("modal", [True, False])
def test_response_to_some_inputs_equals_zero_rows(modal):
    a, b, w, rng = _random_lti(5)
    lti = DiscreteLTI(a, b, 0.01)
    if not modal:
        lti.modal = False
        lti.t, lti.q = scipy.linalg.schur(lti.phi.astype(complex), output="complex")
    readout = rng.standard_normal((3, a.shape[0]))
    x0 = rng.standard_normal(a.shape[0])
    for inputs in (slice(2, None), np.array([0, 3])):
        full = np.zeros_like(w)
        full[inputs] = w[inputs]
        ref = lti.simulate(full, x0=x0, readout=readout)
        got = lti.simulate(w[inputs], x0=x0, readout=readout, inputs=inputs)
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-12 * np.abs(ref).max())


def test_anderson_step_is_the_textbook_formula():
    """x_{k+1} = x_k + f_k - (dX + dF) gamma, gamma = argmin |f_k - dF gamma|."""
    rng = np.random.default_rng(7)
    size, depth = 40, 3
    a = rng.standard_normal((size, size))
    a *= 0.6 / np.max(np.abs(np.linalg.eigvals(a)))        # a contraction
    c = rng.standard_normal(size)

    def residual(x):                          # a linear fixed point x = a x + c
        return a @ x + c - x
    mixing = _Anderson(size, depth)
    xs, fs = [], []
    x = np.zeros(size)
    for _ in range(30):
        f = residual(x)
        xs.append(x)
        fs.append(f)
        new = mixing.step(x, f)
        hist = slice(max(0, len(xs) - 1 - depth), len(xs))
        dx = np.diff(np.array(xs[hist]), axis=0).T
        dfm = np.diff(np.array(fs[hist]), axis=0).T
        expected = x + f
        if dfm.size:
            gamma = np.linalg.lstsq(dfm, f, rcond=None)[0]
            expected = expected - (dx + dfm) @ gamma
        np.testing.assert_allclose(new, expected, rtol=1e-9, atol=1e-9)
        x = new
    assert np.max(np.abs(residual(x))) < 1e-6        # and it converges


def test_relaxation_stops_within_its_tolerance_of_the_fixed_point():
    """The collocation solution does not depend on the start or the mixing: the default
    tol (1e-8 of the stretches) lands within a few tol of a run taken to 1e-13."""
    from seatfit.simulate import random_excitation, simulate
    motion = random_excitation(20.0, 100.0, 0.5, np.random.default_rng(11), (0.25, 30.0))
    model = "vertical-8dof-localised-nl"
    loose = simulate(model, motion, outputs=["AMzz"])
    tight = simulate(model, motion, outputs=["AMzz"], tol=1e-13)
    assert tight.iterations > loose.iterations
    for key, d in tight.stretch.items():
        assert np.max(np.abs(loose.stretch[key] - d)) < 1e-7 * np.max(np.abs(d)), key
    am = tight.outputs["AMzz"]
    assert np.max(np.abs(loose.outputs["AMzz"] - am)) < 1e-7 * np.max(np.abs(am))


# -- per-call paths against independent computations ----------------------------------
def _symbolic_model(model, params):
    """M, C, K, b_k, b_c and each element's (g, gu, unit direction) of one parameter set,
    from the symbolic kinematics evaluated by sympy substitution (not the numeric plan)."""
    d = _Derivation(model.spec, compile_numeric=False)
    values = {d.pmap[n]: float(v) for n, v in zip(model.param_names, params)}

    def num(expr):
        return np.array(sp.Matrix([expr]).subs(values).evalf(), dtype=float) \
            if not isinstance(expr, sp.MatrixBase) else \
            np.array(expr.subs(values).evalf(), dtype=float)

    def par(name):
        return float(num(d.param(name))[0, 0])
    n = len(d.q)
    m = np.zeros((n, n))
    for b in d.moving:
        jac = num(d.jac[b.name])
        m += par(b.mass) * jac.T @ jac
        if b.angle is not None:
            a = num(d.ang[b.name])
            m += par(b.inertia) * a.T @ a
    k, c, b_k, b_c = np.zeros((n, n)), np.zeros((n, n)), np.zeros(n), np.zeros(n)
    elements = []
    for e in model.spec.elements:
        g_sym, gu_sym = d.symbolic_deflection(e)
        g, gu = num(g_sym)[:, 0], float(num(gu_sym)[0, 0])
        ke, ce = par(e.k), par(e.c)
        k += ke * np.outer(g, g)
        c += ce * np.outer(g, g)
        b_k -= ke * gu * g
        b_c -= ce * gu * g
        direction = num(d.direction(e))[:, 0] if e.type == "spring_damper" else None
        unit = direction / np.linalg.norm(direction) if direction is not None else None
        elements.append((e.key, ke, ce, g, gu, unit))
    return m, c, k, b_k, b_c, elements


def test_assembly_equals_the_symbolic_kinematics():
    """M, C, K, b_k, b_c of the 8-DOF model for a batch of parameter sets equal sympy's
    substitution into the derived kinematics, set by set."""
    model = build("vertical-8dof-localised")
    rng = np.random.default_rng(11)
    P = model.defaults * rng.uniform(0.7, 1.3, (3, model.defaults.size))
    fast = model.matrices(P)
    for i, params in enumerate(P):
        for got, want in zip(fast, _symbolic_model(model, params)[:5]):
            np.testing.assert_allclose(got[i], want, rtol=1e-12,
                                       atol=1e-12 * np.abs(want).max())


def test_localised_apparent_masses_equal_a_per_frequency_solve():
    """Each localised apparent mass is the force its seat springs pass into the body along
    the output axis over the seat acceleration: sum_e -(k_e + jw c_e) delta_e (n_e . axis)
    / (-w^2), with delta_e = g_e . H + gu_e and H = (K - w^2 M + jw C)^-1 (b_k + jw b_c)
    solved frequency by frequency."""
    model = build("vertical-8dof-localised")
    rng = np.random.default_rng(12)
    P = model.defaults * rng.uniform(0.7, 1.3, (3, model.defaults.size))
    freq = np.arange(1, 61) * 0.25
    batched = model.frf(freq, P)
    axes = {"z": np.array([0.0, 1.0]), "x": np.array([1.0, 0.0])}
    for i, params in enumerate(P):
        m, c, k, b_k, b_c, elements = _symbolic_model(model, params)
        by_key = {key: rest for key, *rest in elements}
        single = model.frf(freq, params)
        for name, o in model.spec.outputs.items():
            want = np.empty(freq.size, complex)
            for f_i, w in enumerate(2 * np.pi * freq):
                h = np.linalg.solve(k - w ** 2 * m + 1j * w * c, b_k + 1j * w * b_c)
                force = 0.0
                for key in o.elements:
                    ke, ce, g, gu, unit = by_key[key]
                    force += -(ke + 1j * w * ce) * (g @ h + gu) * (unit @ axes[o.direction])
                want[f_i] = force / (-w ** 2)
            np.testing.assert_allclose(batched[name][i], want, rtol=1e-9,
                                       atol=1e-9 * np.abs(want).max(), err_msg=name)
            np.testing.assert_array_equal(single[name], batched[name][i])


def test_chain_frf_of_one_set_equals_hand_assembled_matrices():
    """lateral-3dof-B, one parameter set (the single-set call a fit's polish makes): the
    apparent mass and the three transmissibilities against the chain's hand-written 3x3
    dynamic stiffness solved per frequency."""
    model = build("lateral-3dof-B")
    p = dict(zip(model.param_names, model.defaults * np.linspace(0.8, 1.2, model.defaults.size)))
    freq = np.linspace(0.25, 20.0, 80)
    got = model.frf(freq, p)
    evaluator = model.evaluator(freq)
    again = evaluator(np.array([[p[n] for n in model.param_names]]))
    for f_i, f in enumerate(freq):
        w = 2 * np.pi * f
        z1, z2, z3 = (p[f"k{j}"] + 1j * w * p[f"c{j}"] for j in (1, 2, 3))
        dyn = np.array([[z1 + z2, -z2, 0], [-z2, z2 + z3, -z3], [0, -z3, z3]]) - \
            w ** 2 * np.diag([p["m1"], p["m2"], p["m3"]])
        y = np.linalg.solve(dyn, np.array([z1, 0, 0]))          # per unit base displacement
        am = p["m_f"] + p["m1"] * y[0] + p["m2"] * y[1] + p["m3"] * y[2]
        np.testing.assert_allclose(got["apparent_mass"][f_i], am, rtol=1e-10)
        for j, name in enumerate(("H1b", "H2b", "H3b")):
            np.testing.assert_allclose(got[name][f_i], y[j], rtol=1e-10)
    for name in model.output_names:
        np.testing.assert_array_equal(again[name][0], got[name])


def test_problem_objective_equals_the_modphase_formula(eight_quantities):
    """FitProblem.objective (targets prepared once) against Liu & Qiu's eq. (1) written out
    over the eight targets, on the model's responses computed target by target."""
    union, _ = eight_quantities
    rng = np.random.default_rng(13)
    X = union.x0 * rng.uniform(0.5, 2.0, (4, union.x0.size))
    P = union.model_params(X)
    total = np.zeros(len(X))
    for m in union.measured:
        model = union.model.frf(m.frf.freq_hz, P, outputs=[m.output])[m.output]
        meas = m.frf.H
        w_phase = np.mean(np.abs(meas) ** 2)
        total += np.sum((np.abs(model) - np.abs(meas)) ** 2 +
                        w_phase * np.angle(model * np.conj(meas)) ** 2, axis=1)
    np.testing.assert_allclose(union.objective(X), np.sqrt(total), rtol=1e-12)
    r = union.residuals(X)
    np.testing.assert_allclose(np.sqrt(np.sum(r ** 2, axis=1)), np.sqrt(total), rtol=1e-12)


@pytest.mark.parametrize("name, options", [("nie", {}), ("nie", {"mode": "complex"}),
                                           ("qe_complex", {}), ("qe_modulus", {}),
                                           ("modphase", {"w_phase": 2.5})])
def test_prepared_total_equals_the_targets_one_by_one(name, options):
    """objectives.Total (checked and prepared once) gives the sum of each target's own
    evaluate, scaled, for every objective; and the same value on a second call."""
    rng = np.random.default_rng(14)
    targets, models, want = [], [], 0.0
    for size, scale in ((30, 1.0), (45, 3.5)):
        f = np.sort(rng.uniform(0.5, 20.0, size))
        meas = rng.normal(size=size) + 1j * rng.normal(size=size) + 4
        w = rng.uniform(0.5, 1.5, size)
        model = meas + 0.3 * (rng.normal(size=(3, size)) + 1j * rng.normal(size=(3, size)))
        targets.append(objectives.Target(meas, f, w, scale, f"t{size}"))
        models.append(model)
        r = objectives.residuals(name, meas, model, f, w, **options)
        want = want + np.sum(r ** 2, axis=1) / scale
    prepared = objectives.Total(name, targets, **options)
    want = objectives.get(name).finish(want)
    np.testing.assert_allclose(prepared.value(models), want, rtol=1e-13)
    np.testing.assert_array_equal(prepared.value(models), prepared.value(models))
    np.testing.assert_array_equal(objectives.total(name, targets, models, **options),
                                  prepared.value(models))


def test_problem_prepares_its_objective_once(eight_quantities):
    """Targets and options are checked at the first evaluation (a session with bad data
    fails its own fit, not the planning of all), then the prepared objective is reused."""
    union, _ = eight_quantities
    bad = FitProblem(union.model, union.parameters, union.measured, "modphase",
                     {"w_phse": 1.0})
    with pytest.raises(FitError, match="unknown option 'w_phse'"):
        bad.objective(bad.x0[None, :])
    negative = FitProblem(union.model, union.parameters, union.measured, "modphase",
                          {"w_mod": -1.0})
    with pytest.raises(FitError, match="w_mod=-1.0"):
        negative.residuals(negative.x0[None, :])
    union.objective(union.x0[None, :])
    prepared = union._prepared
    union.objective(union.x0[None, :])
    assert union._prepared is prepared
    with pytest.raises(FitError, match="model FRF must have shape"):
        prepared[0].value([np.ones((1, 3))] * len(union.measured))
