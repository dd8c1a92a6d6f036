"""Synthetic recovery of vertical-8dof-localised by Box's Complex method from Table 2.

Data: the model's own eight apparent masses (Table 1; B.26-B.31) at TRUTH, noise-free, on
the study's grids (section 2.2): 0.25-15 Hz at 0.25 Hz for the vertical quantities,
1.5-15 Hz for the cross-axis ones; objective modphase (eq. 1, all eight inside one root).

TRUTH: Table 4's k0 (the study's 0.25 m/s^2 stiffnesses) for the five free parameters,
Table 2 for the others (fixed at their truth). Two truths lie outside the first Complex
boundaries (half/double of Table 2): kfz = 64,537 N/m is 4.7 x its start (two
re-centrings: 27,468 -> 54,936 -> 109,872 N/m) and ktx = 23,217 N/m is 2.09 x (one). Hard
limits: Table 2 / 8 .. x 8 (three doublings), as configs/vertical-8dof-localised.yaml.

Scope: five free parameters for Box's method alone (Liu & Qiu's procedure). With all 24
free it closes in too slowly: its complex shrinks below ftol far from the minimum and
the re-centring rounds creep (benchmarks/bench_8dof.py: E = 23 after 10 s, 21 parameters
more than 1 % off). ``polish="gradient"`` finishes with the gradient method from its
result, and then all 24 are recovered: the second test, on a truth that differs from
Table 2 in every parameter.

Tolerance: every free parameter within 0.5 % of its truth; the run ends with all
parameters inside their bounds (Liu & Qiu's acceptance) after re-centring.
"""

import numpy as np

from seatfit.fit.optimizers import complex_box
from seatfit.fit.problem import FitProblem, Measured, parameter_set
from seatfit.models.mechanism import build
from seatfit.spectral.frf import FRF

TABLE2 = dict(ktz=125424, kmz=13734, kfz=13734, kv=27400, ktx=11100, kmx=11100, kfx=11100,
              ctz=1010, cmz=80, cfz=80, cv=195, ctx=659, cmx=45, cfx=45,
              kjt=477, kj1=477, kj2=1040, kj3=1210, kj4=10,
              cjt=6.72, cj1=6.72, cj2=54.4, cj3=8.17, cj4=5)
TRUTH = dict(TABLE2, ktz=86423.0, kmz=18873.0, kfz=64537.0, kv=27216.0, ktx=23217.0)
FREE = ("ktz", "kmz", "kfz", "kv", "ktx")
F_VERTICAL = np.arange(1, 61) * 0.25
F_CROSS = np.arange(6, 61) * 0.25


def problem(truth=TRUTH, free=FREE, build_model=build, problem_class=FitProblem, **kwargs):
    """The eight-quantity problem on noise-free data at ``truth``: ``free`` parameters
    within Table 2 / 8 .. x 8, the others fixed at their truth. ``build_model`` and
    ``problem_class`` let benchmarks/bench_8dof.py time other code on the same problem."""
    model = build_model("vertical-8dof-localised")
    measured = []
    for o in model.output_names:
        f = F_VERTICAL if o.startswith("AMzz") else F_CROSS
        measured.append(Measured("synthetic", o, o, FRF(f, model.frf(f, truth, outputs=[o])[o], "kg")))
    ps = parameter_set(model, bounds={n: (TABLE2[n] / 8, TABLE2[n] * 8) for n in free},
                       fixed={n: truth[n] for n in TABLE2 if n not in free})
    return problem_class(model, ps, measured, "modphase", **kwargs)


def test_truths_outside_the_first_bounds():
    spec = build("8dof").spec
    outside = [n for n in FREE if not spec.parameters[n].bounds[0] <= TRUTH[n] <= spec.parameters[n].bounds[1]]
    assert outside == ["kfz", "ktx"]
    assert all(spec.parameters[n].value == TABLE2[n] for n in TABLE2)


def test_complex_recovers_with_recentring():
    prob = problem()
    assert np.allclose(prob.x0, [TABLE2[n] for n in prob.names])
    result = complex_box.minimize(prob, np.random.default_rng(1), ftol=1e-7)
    errors = {n: x / TRUTH[n] - 1 for n, x in zip(prob.names, result.x)}
    assert max(abs(e) for e in errors.values()) < 0.005, errors
    assert result.success, result.message
    rounds = result.extra["rounds"]
    assert len(rounds) >= 3                                   # kfz needs two re-centrings
    assert "kfz" in rounds[0]["on_bound"]
    assert result.fun < 1e-4


def test_complex_with_polish_recovers_all_24_parameters():
    """Truth: every parameter of Table 2 times a seeded factor in [0.6, 1.6], and kfz and
    ktx outside the first bounds; all 24 free within the hard limits (Table 2 / 8 .. x 8)."""
    factors = np.exp(np.random.default_rng(1).uniform(np.log(0.6), np.log(1.6), len(TABLE2)))
    truth = {n: v * f for (n, v), f in zip(TABLE2.items(), factors)}
    truth.update(kfz=TRUTH["kfz"], ktx=TRUTH["ktx"])
    prob = problem(truth, free=tuple(TABLE2))
    result = complex_box.minimize(prob, np.random.default_rng(1), maxiter=500, polish="gradient")
    errors = {n: x / truth[n] - 1 for n, x in zip(prob.names, result.x)}
    assert len(errors) == 24 and max(abs(e) for e in errors.values()) < 1e-3, errors
    assert result.extra["unpolished_fun"] > 1.0        # Box's method alone stopped far away
    assert result.fun < 1e-6 and "polished by least squares from its result" in result.message

