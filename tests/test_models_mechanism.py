"""The mechanism: a planar two-link pendulum on a spring seat against its hand-derived
equations, random chain models (hypothesis), and the FRF sign convention (scipy)."""

import numpy as np
import pytest
import scipy.linalg
import scipy.signal
import yaml
from hypothesis import given, settings, strategies as st

from seatfit.errors import ModelError
from seatfit.models.mechanism import build, symbolic_matrices
from seatfit.models.spec import spec_from_dict

PENDULUM = yaml.safe_load("""
name: seat-pendulum
plane: xz
excitation: z
gravity: g
coordinates:
  z0: {units: m}
  th1: {reference: th1_0, units: rad}
  th2: {reference: th2_0, units: rad}
bodies:
  seat: {mass: m0, x: 0, z: z0}
  link1: {mass: m1, inertia: J1, x: L1/2*cos(th1), z: z0 + L1/2*sin(th1), angle: th1}
  link2: {mass: m2, inertia: J2, x: L1*cos(th1) + L2/2*cos(th2),
          z: z0 + L1*sin(th1) + L2/2*sin(th2), angle: th2}
points:
  tip: {x: L1*cos(th1) + L2*cos(th2), z: z0 + L1*sin(th1) + L2*sin(th2)}
elements:
  - {type: spring_damper, between: [base, seat], direction: [0, 1], k: k0, c: c0}
  - {type: torsional_spring_damper, between: [base, link1], k: kt1, c: ct1}
  - {type: torsional_spring_damper, between: [link1, link2], k: kt2, c: ct2}
outputs:
  am: {kind: apparent_mass, interface: base}
  am_spring: {kind: apparent_mass, elements: [k0]}
  T_link2: {kind: transmissibility, body: link2}
  T_link2_x: {kind: transmissibility, body: link2, direction: x}
  T_tip: {kind: transmissibility, point: tip}
  R_link2: {kind: transmissibility, body: link2, direction: rotation}
parameters:
  m0: {value: 8.0, bounds: [0, 50], units: kg}
  m1: {value: 30.0, bounds: [0, 80], units: kg}
  m2: {value: 6.0, bounds: [0, 20], units: kg}
  J1: {value: 1.2, bounds: [0, 5], units: kg m^2}
  J2: {value: 0.05, bounds: [0, 1], units: kg m^2}
  L1: {value: 0.55, bounds: [0.1, 1], units: m, vary: false}
  L2: {value: 0.3, bounds: [0.1, 1], units: m, vary: false}
  th1_0: {value: 1.3, bounds: [0, 3.2], units: rad, vary: false}
  th2_0: {value: 1.7, bounds: [0, 3.2], units: rad, vary: false}
  k0: {value: 60000, bounds: [0, 200000], units: N/m}
  c0: {value: 900, bounds: [0, 5000], units: N s/m}
  kt1: {value: 2500, bounds: [0, 10000], units: N m/rad}
  ct1: {value: 60, bounds: [0, 500], units: N m s/rad}
  kt2: {value: 400, bounds: [0, 5000], units: N m/rad}
  ct2: {value: 8, bounds: [0, 500], units: N m s/rad}
  g: {value: 9.81, bounds: [0, 10], units: m/s^2, vary: false}
""")


def pendulum_closed_form(p):
    """Hand-derived M, C, K, b_k, b_c for q = (z0, th1, th2) (Lagrange, small motion)."""
    c1, s1, c2, s2 = np.cos(p["th1_0"]), np.sin(p["th1_0"]), np.cos(p["th2_0"]), np.sin(p["th2_0"])
    L1, L2, m0, m1, m2 = p["L1"], p["L2"], p["m0"], p["m1"], p["m2"]
    M = np.array([
        [m0 + m1 + m2, (m1 / 2 + m2) * L1 * c1, m2 * L2 / 2 * c2],
        [(m1 / 2 + m2) * L1 * c1, m1 * L1**2 / 4 + m2 * L1**2 + p["J1"],
         m2 * L1 * L2 / 2 * np.cos(p["th1_0"] - p["th2_0"])],
        [m2 * L2 / 2 * c2, m2 * L1 * L2 / 2 * np.cos(p["th1_0"] - p["th2_0"]),
         m2 * L2**2 / 4 + p["J2"]]])
    K = np.array([[p["k0"], 0, 0],
                  [0, p["kt1"] + p["kt2"] - p["g"] * (m1 / 2 + m2) * L1 * s1, -p["kt2"]],
                  [0, -p["kt2"], p["kt2"] - p["g"] * m2 * L2 / 2 * s2]])
    C = np.array([[p["c0"], 0, 0], [0, p["ct1"] + p["ct2"], -p["ct2"]],
                  [0, -p["ct2"], p["ct2"]]])
    return M, C, K, np.array([p["k0"], 0, 0]), np.array([p["c0"], 0, 0])


@pytest.fixture(scope="module")
def pendulum():
    spec = spec_from_dict(PENDULUM, where="<test pendulum>")
    return spec, build(spec), {k: v.value for k, v in spec.parameters.items()}


def test_planar_pendulum_matrices_match_closed_form(pendulum):
    _, model, p = pendulum
    got = model.matrices(p)
    for a, b in zip(got, pendulum_closed_form(p)):
        assert np.allclose(a, b, rtol=1e-12, atol=1e-9)


def test_planar_pendulum_frf_matches_closed_form(pendulum):
    _, model, p = pendulum
    M, C, K, bk, bc = pendulum_closed_form(p)
    freq = np.linspace(0.2, 30, 120)
    s = 2j * np.pi * freq
    H = np.array([np.linalg.solve(K + si * C + si**2 * M, bk + si * bc) for si in s])
    c1, c2 = np.cos(p["th1_0"]), np.cos(p["th2_0"])
    s1, s2 = np.sin(p["th1_0"]), np.sin(p["th2_0"])
    jz2 = np.array([1, p["L1"] * c1, p["L2"] / 2 * c2])            # d z_link2 / dq
    jx2 = np.array([0, -p["L1"] * s1, -p["L2"] / 2 * s2])          # d x_link2 / dq
    jz_tip = np.array([1, p["L1"] * c1, p["L2"] * c2])
    total = p["m0"] + p["m1"] + p["m2"]
    out = model.frf(freq, p)
    rel = lambda a, b: np.max(np.abs(a - b) / np.abs(b))
    assert rel(out["T_link2"], H @ jz2) < 1e-9
    assert rel(out["T_link2_x"], H @ jx2) < 1e-9
    assert rel(out["T_tip"], H @ jz_tip) < 1e-9
    assert rel(out["R_link2"], H[:, 2]) < 1e-9
    spring_force = (p["k0"] + s * p["c0"]) * (1 - H[:, 0]) / s**2     # k0 (zb - z0) / ab
    assert rel(out["am"], spring_force) < 1e-9
    assert rel(out["am_spring"], spring_force) < 1e-9
    # momentum form written out: sum of m a_z over base acceleration
    momentum = p["m0"] * H[:, 0] + p["m1"] * (H @ [1, p["L1"] / 2 * c1, 0]) + p["m2"] * (H @ jz2)
    assert rel(out["am"], momentum) < 1e-9
    low = model.frf([1e-3], p)
    assert abs(low["am"][0] - total) < 1e-6 * total
    assert abs(low["T_link2"][0] - 1) < 1e-6


def test_planar_pendulum_modes_match_scipy(pendulum):
    _, model, p = pendulum
    M, C, K, _, _ = pendulum_closed_form(p)
    n = 3
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-np.linalg.solve(M, K), -np.linalg.solve(M, C)]])
    lam = scipy.linalg.eigvals(A)
    lam = lam[lam.imag > 0]
    expected = sorted(zip(lam.imag / (2 * np.pi), -lam.real / np.abs(lam)))
    assert np.allclose(model.modes(p), expected, rtol=1e-9)


def test_symbolic_matrices_match_closed_form(pendulum):
    spec, _, p = pendulum
    sym = symbolic_matrices(spec)
    names = list(spec.parameters)
    import sympy as sp
    subs = {sp.Symbol(n, real=True): p[n] for n in names}
    M, C, K, bk, bc = pendulum_closed_form(p)
    assert np.allclose(np.array(sym["M"].subs(subs), dtype=float), M)
    assert np.allclose(np.array(sym["K"].subs(subs), dtype=float), K)


def test_frf_sign_convention_matches_scipy_freqs():
    """SDOF base excitation: T(s) = (c s + k) / (m s^2 + c s + k), e^{+jwt}."""
    spec = spec_from_dict(yaml.safe_load("""
name: sdof
direction: z
coordinates: [z1]
bodies: {m1: {mass: m, position: z1}}
elements: [{type: spring_damper, between: [base, m1], k: k, c: c}]
outputs: {T: {kind: transmissibility, body: m1}, am: {kind: apparent_mass}}
parameters:
  m: {value: 50, bounds: [0, 100], units: kg}
  k: {value: 40000, bounds: [0, 1e6], units: N/m}
  c: {value: 800, bounds: [0, 1e4], units: N s/m}
"""))
    model = build(spec)
    freq = np.linspace(0.5, 20, 200)
    _, expected = scipy.signal.freqs([800, 40000], [50, 800, 40000], worN=2 * np.pi * freq)
    out = model.frf(freq)
    assert np.allclose(out["T"], expected, rtol=1e-10)
    assert np.all(np.angle(out["T"][freq > 5]) < 0)            # the body lags the base
    assert np.allclose(out["am"], 50 * expected, rtol=1e-10)


def test_batched_parameter_sets_match_single_and_solve(pendulum):
    _, model, p = pendulum
    rng = np.random.default_rng(3)
    base = np.array([p[n] for n in model.param_names])
    sets = base * rng.uniform(0.7, 1.3, size=(25, base.size))
    freq = np.linspace(0.3, 25, 50)
    batched = model.frf(freq, sets)
    solved = model.frf(freq, sets, method="solve")
    single = model.frf(freq, sets[7])
    for name in model.output_names:
        assert batched[name].shape == (25, 50)
        assert np.allclose(batched[name], solved[name], rtol=1e-9, atol=0)
        assert np.allclose(batched[name][7], single[name], rtol=1e-12)


def test_singular_mass_falls_back_to_solve():
    model = build("lateral-3dof-B")
    p = {"m3": 0.0}
    freq = np.linspace(0.5, 10, 20)
    out = model.frf(freq, p)["apparent_mass"]
    assert np.all(np.isfinite(out))
    with pytest.raises(ModelError, match="ill-conditioned"):
        model.frf(freq, p, method="modal")


def test_a_coordinate_with_nothing_raises_alone_or_is_nan_in_a_batch():
    """m3 = k3 = c3 = 0 leaves y3 with no mass, stiffness or damping: frf raises; an
    optimiser's evaluator gives that set NaN and the other set its own response."""
    model = build("lateral-3dof-B")
    freq = np.linspace(0.5, 10, 20)
    empty = {"m3": 0.0, "k3": 0.0, "c3": 0.0}
    with pytest.raises(ModelError, match="singular"):
        model.frf(freq, empty)
    sets = np.array([model.param_array(empty)[0][0], model.param_array(None)[0][0]])
    out = model.evaluator(freq, ["apparent_mass"], singular="nan")(sets)["apparent_mass"]
    assert np.all(np.isnan(out[0]))
    np.testing.assert_allclose(out[1], model.frf(freq)["apparent_mass"], rtol=1e-12)


def test_frf_rejects_bad_input():
    model = build("lateral-3dof-B")
    with pytest.raises(ModelError, match="freq_hz"):
        model.frf([0.0, 1.0])
    with pytest.raises(ModelError, match="unknown parameters"):
        model.frf([1.0], {"k9": 1.0})
    with pytest.raises(ModelError, match="shape"):
        model.frf([1.0], np.ones(3))
    with pytest.raises(ModelError, match="unknown outputs"):
        model.frf([1.0], outputs=["nope"])


# ---- random chain models ---------------------------------------------------------------
@st.composite
def chains(draw):
    n = draw(st.integers(1, 5))
    links = []
    for i in range(1, n + 1):                 # every body hangs on something earlier
        links.append((draw(st.sampled_from(["base", "ground"] + [f"b{j}" for j in range(1, i)])),
                      f"b{i}"))
    for _ in range(draw(st.integers(0, 3))):
        a, b = draw(st.permutations(["base", "ground"] + [f"b{j}" for j in range(1, n + 1)]))[:2]
        if not {a, b} <= {"base", "ground"}:
            links.append((a, b))
    values = st.floats(1.0, 1e4)
    masses = [draw(st.floats(0.5, 80.0)) for _ in range(n)]
    ks = [draw(values) for _ in links]
    cs = [draw(st.floats(0.0, 500.0)) for _ in links]
    return n, links, masses, ks, cs


def chain_spec(n, links):
    return spec_from_dict({
        "name": "random-chain", "direction": "z",
        "coordinates": [f"q{i}" for i in range(1, n + 1)],
        "bodies": {"rigid": {"mass": "m_r", "moves_with": "base"},
                   **{f"b{i}": {"mass": f"m{i}", "position": f"q{i}"} for i in range(1, n + 1)}},
        "elements": [{"type": "spring_damper", "name": f"e{j}", "between": list(link),
                      "k": f"k{j}", "c": f"c{j}"} for j, link in enumerate(links)],
        "outputs": {"am": {"kind": "apparent_mass"},
                    **{f"T{i}": {"kind": "transmissibility", "body": f"b{i}"}
                       for i in range(1, n + 1)}},
        "parameters": {"m_r": {"value": 3.0, "bounds": [0, 10], "units": "kg"},
                       **{f"m{i}": {"value": 1.0, "bounds": [0, 100], "units": "kg"}
                          for i in range(1, n + 1)},
                       **{f"{x}{j}": {"value": 1.0, "bounds": [0, 1e5], "units": u}
                          for j in range(len(links)) for x, u in (("k", "N/m"), ("c", "N s/m"))}},
    })


@settings(max_examples=30, deadline=None)
@given(chains())
def test_random_chain_matrices_symmetric_psd_and_as_assembled_by_hand(chain):
    n, links, masses, ks, cs = chain
    model = build(chain_spec(n, links))
    p = {"m_r": 3.0, **{f"m{i + 1}": m for i, m in enumerate(masses)},
         **{f"k{j}": k for j, k in enumerate(ks)}, **{f"c{j}": c for j, c in enumerate(cs)}}
    M, C, K, bk, bc = model.matrices(p)
    K_hand, C_hand, bk_hand = np.zeros((n, n)), np.zeros((n, n)), np.zeros(n)
    for (a, b), k, c in zip(links, ks, cs):
        idx = [None if x in ("base", "ground") else int(x[1:]) - 1 for x in (a, b)]
        for mat, v in ((K_hand, k), (C_hand, c)):
            for i in idx:
                if i is not None:
                    mat[i, i] += v
            if None not in idx:
                mat[idx[0], idx[1]] -= v
                mat[idx[1], idx[0]] -= v
        if "base" in (a, b):
            bk_hand[[i for i in idx if i is not None][0]] += k
    assert np.allclose(M, np.diag(masses))
    assert np.allclose(K, K_hand) and np.allclose(C, C_hand) and np.allclose(bk, bk_hand)
    for mat in (M, K, C):
        assert np.allclose(mat, mat.T)
        assert np.linalg.eigvalsh(mat).min() >= -1e-9 * max(1.0, np.abs(mat).max())
    if not any("ground" in link for link in links):
        f_low = 1e-3 * np.sqrt(min(ks) / sum(masses)) / (2 * np.pi)   # far below any mode
        out = model.frf([f_low], p)
        assert abs(out["am"][0] - (3.0 + sum(masses))) < 1e-5 * (3.0 + sum(masses))
        for i in range(1, n + 1):
            assert abs(out[f"T{i}"][0] - 1) < 1e-5
