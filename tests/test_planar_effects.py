"""link and attached_mass on a planar model (vertical-7dof), checked against hand-derived
kinematics: the trunk's centre of mass and its back point B22 differentiated by hand at the
reference posture, and an attached mass condensed onto its host by hand."""

import math

import numpy as np
import pytest
import yaml

from conftest import welch_expected, write_config
from seatfit import pipeline
from seatfit.config import load_config
from seatfit.diagnose.residuals import Failure
from seatfit.diagnose.candidates import candidates, variants
from seatfit.effects import apply_effects
from seatfit.errors import ConfigError
from seatfit.io.store import transaction, write_tree
from seatfit.models.mechanism import build
from seatfit.models.spec import load_model
from seatfit.spectral.frf import FRF

# coordinates of vertical-7dof: x_h, z_h, th1, th2, th3, th4, th5


def _values(spec):
    return {n: p.value for n, p in spec.parameters.items()}


def trunk_jacobians(p, point):
    """(Jx, Jz) of a trunk point at the reference posture, differentiated by hand.

    Centre of mass: (x_h + L2/2 cos th2, z_h + L2/2 sin th2); back point B22:
    (x_h - T2/2 sin th2 + d22 cos th2, z_h + T2/2 cos th2 + d22 sin th2)."""
    th = p["th2_0"]
    jx, jz = np.zeros(7), np.zeros(7)
    jx[0] = jz[1] = 1.0
    if point is None:
        jx[3], jz[3] = -p["L2"] / 2 * math.sin(th), p["L2"] / 2 * math.cos(th)
    else:
        assert point == "B22"
        jx[3] = -p["T2"] / 2 * math.cos(th) - p["d22"] * math.sin(th)
        jz[3] = -p["T2"] / 2 * math.sin(th) + p["d22"] * math.cos(th)
    return jx, jz


@pytest.mark.parametrize("to", ["ground", "base"])
@pytest.mark.parametrize("point, direction", [(None, None), (None, "x"), ("B22", "x"),
                                              ("B22", 2.0)])
def test_a_link_adds_k_d_dT_at_the_point_to_the_stiffness(to, point, direction):
    base = load_model("vertical-7dof")
    k, c = 3.0e4, 700.0
    effect = {"effect": "link", "at": "trunk", "to": to, "k": k, "c": c}
    effect.update({} if point is None else {"point": point})
    effect.update({} if direction is None else {"direction": direction})
    spec = apply_effects(base, [effect])
    p = _values(base)
    jx, jz = trunk_jacobians(p, point)
    # default direction: the excitation axis, z; a number: an angle from +x towards +z
    angle = {None: math.pi / 2, "x": 0.0}.get(direction, direction)
    g = math.cos(angle) * jx + math.sin(angle) * jz          # stretch per coordinate
    # stretch per unit base displacement (the base moves along z): -sin(angle) for base
    gu = -math.sin(angle) if to == "base" else 0.0
    before, after = build(base).matrices(), build(spec).matrices()
    np.testing.assert_allclose(after.K - before.K, k * np.outer(g, g), atol=1e-6 * k)
    np.testing.assert_allclose(after.C - before.C, c * np.outer(g, g), atol=1e-6 * c)
    np.testing.assert_allclose(after.M, before.M, rtol=1e-12, atol=1e-12)
    # potential k/2 (g.q + gu u)^2: generalised force -k gu g per unit base displacement
    np.testing.assert_allclose(after.b_k - before.b_k, -k * gu * g, atol=1e-6 * k)
    np.testing.assert_allclose(after.b_c - before.b_c, -c * gu * g, atol=1e-6 * c)
    assert {"k_l_trunk", "c_l_trunk"} <= set(spec.parameters)        # the chain's names


def test_a_link_to_ground_holds_the_trunk_still_at_low_frequency_a_link_to_base_moves_it():
    """Static check: a very stiff vertical link at the trunk's centre of mass pins its
    vertical motion to the far end: 0 for ground, the base's own for base."""
    base = load_model("vertical-7dof")
    spec_g, spec_b = (apply_effects(base, [{"effect": "link", "at": "trunk", "to": to,
                                            "k": 1.0e8, "c": 0.0}]) for to in ("ground", "base"))
    spec_g, spec_b = (s.extend(outputs={"com": {"kind": "transmissibility", "body": "trunk",
                                                "direction": "z"}}) for s in (spec_g, spec_b))
    f = np.array([0.05])
    assert abs(build(spec_g).frf(f, outputs=["com"])["com"][0]) < 2e-3
    assert build(spec_b).frf(f, outputs=["com"])["com"][0] == pytest.approx(1.0, abs=2e-3)


@pytest.mark.parametrize("point, direction", [(None, None), ("B22", "x"), (None, "free")])
def test_an_attached_mass_at_its_resonance_matches_the_host_with_its_impedance(point,
                                                                                direction):
    """A mass m on k, c along d at point P, carried by P across d, acts on the host as
    f_d = k* w^2 m / (k* - w^2 m) (k* = k + j w c) along d and as m across d; the host's
    chest transmissibility with that impedance (solved here) equals the effect's. A free
    direction is the fitted angle th_a_trunk (here 1.1 rad from +x towards +z)."""
    base = load_model("vertical-7dof")
    m, f0, zeta = 4.0, 6.5, 0.15
    effect = {"effect": "attached_mass", "at": "trunk", "f0_hz": f0, "mass_kg": m,
              "zeta": zeta}
    effect.update({} if direction is None else {"direction": direction})
    effect.update({} if point is None else {"point": point})
    spec = apply_effects(base, [effect])
    p = _values(base)
    k = m * (2 * math.pi * f0) ** 2
    c = 2 * zeta * math.sqrt(k * m)
    jx, jz = trunk_jacobians(p, point)
    angle = {None: math.pi / 2, "x": 0.0, "free": 1.1}[direction]
    j_along = math.cos(angle) * jx + math.sin(angle) * jz
    j_across = -math.sin(angle) * jx + math.cos(angle) * jz
    th = p["th2_0"]
    chest = np.zeros(7)                       # z of the chest IMU: z_h + s sin - h cos
    chest[1], chest[3] = 1.0, p["s_chest"] * math.cos(th) + p["h_chest"] * math.sin(th)
    host = build(base).matrices()
    freq = np.array([0.8 * f0, f0, 1.25 * f0])
    expected = []
    for w in 2 * np.pi * freq:
        ks = k + 1j * w * c
        dyn = (host.K - w ** 2 * host.M + 1j * w * host.C
               - ks * w ** 2 * m / (ks - w ** 2 * m) * np.outer(j_along, j_along)
               - w ** 2 * m * np.outer(j_across, j_across))
        expected.append(chest @ np.linalg.solve(dyn, host.b_k + 1j * w * host.b_c))
    values = {"th_a_trunk": angle} if direction == "free" else None
    got = build(spec).frf(freq, values, outputs=["trunk"])["trunk"]
    np.testing.assert_allclose(got, expected, rtol=1e-8)
    without = build(base).frf(freq, outputs=["trunk"])["trunk"]
    assert np.max(np.abs(got / without - 1)) > 0.05          # the mass is visible there
    assert {"m_a_trunk", "k_a_trunk", "c_a_trunk"} <= set(spec.parameters)


def test_an_attached_mass_on_the_base_rides_along_the_excitation():
    """At the base (vertical-7dof's base moves along z): the uncoupled mass-spring's own
    resonance is a mode of the model, sqrt(k/m)/(2 pi)."""
    spec = apply_effects(load_model("vertical-7dof"),
                         [{"effect": "attached_mass", "at": "base", "f0_hz": 11.0,
                           "mass_kg": 3.0, "zeta": 0.0}])
    assert any(abs(f - 11.0) < 1e-9 for f, _ in build(spec).modes())
    with pytest.raises(ConfigError, match="moves along z only"):
        apply_effects(load_model("vertical-7dof"), [{"effect": "attached_mass", "at": "base",
                                                      "direction": "x"}])


def test_two_links_at_one_body_get_names_that_say_how_they_differ():
    spec = apply_effects(load_model("vertical-7dof"), [
        {"effect": "link", "at": "trunk", "to": "base"},
        {"effect": "link", "at": "trunk", "to": "base", "direction": "x"},
        {"effect": "link", "at": "trunk", "to": "ground", "point": "B21", "direction": "x"}])
    assert [e.key for e in spec.elements[-3:]] == ["link_trunk", "link_trunk_base_x",
                                                   "link_trunk_B21_ground_x"]
    assert {"k_l_trunk", "k_l_trunk_base_x", "c_l_trunk_B21_ground_x"} <= set(spec.parameters)
    chain = apply_effects(load_model("lateral-3dof-B"), [
        {"effect": "link", "at": "m2"}, {"effect": "link", "at": "m2", "to": "base"}])
    assert {"k_l_m2", "c_l_m2", "k_l_m2_base", "c_l_m2_base"} <= set(chain.parameters)


@pytest.mark.parametrize("effect, match", [
    ({"effect": "link", "at": "trunk", "direction": "y"}, "direction='y': expected x, z"),
    ({"effect": "link", "at": "trunk", "point": "B99"}, "point='B99' is not a moving point"),
    ({"effect": "attached_mass", "at": "trunk", "direction": [0, 0]}, "has no length"),
    ({"effect": "attached_mass", "at": "base", "point": "B21"}, "at=base, point='B21'"),
])
def test_bad_planar_arguments_name_the_key(effect, match):
    with pytest.raises(ConfigError, match=match):
        apply_effects(load_model("vertical-7dof"), [effect])
    with pytest.raises(ConfigError, match="omit point and direction"):
        apply_effects(load_model("lateral-3dof-B"), [{"effect": "link", "at": "m2",
                                                      "direction": "x"}])


def test_candidates_on_a_planar_model_try_links_and_attached_masses_everywhere():
    spec = load_model("vertical-7dof")
    peak = Failure("e1", "head", (5.0, 6.0), "peak", 8.0, {"f_hz": 5.5, "delta": 0.3,
                                                          "tau_s": 0.0, "offset": 0j})
    cands = candidates(spec, [peak], {"head": "transmissibility"}, {"head": "head"}, {})
    links = {(c.at, c.effect["to"], c.effect["direction"]) for c in cands
             if c.name == "link"}
    bodies = ["head", "trunk", "thigh", "leg", "foot"]
    assert links == {(b, to, d) for b in bodies
                     for to, d in (("base", "z"), ("base", "x"), ("ground", "z"))}
    assert {c.at for c in cands if c.name == "attached_mass"} == {"base", *bodies}
    for c in cands:                    # every candidate applies to the model
        apply_effects(spec, [c.effect])
    # with a band: an attached mass at a body moves along a fitted direction, and the
    # stiffness range of each holds k = m (2 pi f)^2 of every start it is tried from
    band = (0.25, 22.0)
    cands = candidates(spec, [peak], {"head": "transmissibility"}, {"head": "head"}, {},
                       band_hz=band)
    masses = [c for c in cands if c.name == "attached_mass"]
    assert {c.at for c in masses if c.effect.get("direction") == "free"} == set(bodies)
    for c in masses:
        lo, hi = apply_effects(spec, [c.effect]).parameters[f"k_a_{c.at}"].bounds
        starts = variants(c, band, [peak])
        assert len(starts) == 5 and min(v["f0_hz"] for v in starts) == pytest.approx(1.0)
        for v in starts:
            assert lo < v["mass_kg"] * (2 * math.pi * v["f0_hz"]) ** 2 < hi


# -- diagnose on a synthetic 7-DOF study ---------------------------------------------------

FREQ_7DOF = np.arange(2, 31) * 0.5            # 1..15 Hz, 29 lines (small: the test's runtime)
ERROR = 0.01                                  # normalised random error of the synthetic FRFs
TORSIONAL = dict(k1T=3500.0, k2T=3500.0, k3T=1500.0, k4T=1200.0,
                 c1T=20.0, c2T=60.0, c3T=20.0, c4T=15.0)     # the catalog's values, fixed
BACKREST = {"effect": "link", "at": "trunk", "to": "base", "direction": "x", "k": 1.0e4,
            "c": 500.0}


def _seven_dof_study(study, effect):
    """One session of head, chest, thigh and leg transmissibilities made by vertical-7dof
    with ``effect`` as a Hann Welch estimate on 2 s segments expects them
    (:func:`welch_expected`), 1 % complex noise, the joint torsional parameters fixed (known) to
    keep the search small, fitted: the config's path and each response's largest
    relative change by the effect."""
    path, config = study
    outputs = ["head", "trunk", "thigh", "leg"]
    config["sessions"] = [dict(config["sessions"][0], id="e1", magnitude=1.0)]
    config["estimate"]["quantities"] = [{"name": n, "kind": "transmissibility",
                                         "input": "seat_acc", "output": "torso_acc"}
                                        for n in outputs]      # spectra written below
    config["model"] = {"name": "vertical-7dof", "fixed": TORSIONAL}
    config["fit"] = {"targets": outputs, "objective": "qe_complex", "optimizer": "gradient",
                     "seed": 3, "per": "session"}
    write_config(path, config)
    base = load_model("vertical-7dof")
    truth = apply_effects(base, [effect])
    H = build(truth).frf(FREQ_7DOF)
    H0 = build(base).frf(FREQ_7DOF)
    change = [np.max(np.abs(H[n] / H0[n] - 1)) for n in outputs]
    expected = {n: welch_expected(lambda f, n=n: build(truth).frf(f, outputs=[n])[n],
                                  FREQ_7DOF) for n in outputs}
    rng = np.random.default_rng(0)
    cfg = load_config(path)
    psd = np.full(len(FREQ_7DOF), 1.0 / (FREQ_7DOF[-1] - FREQ_7DOF[0]))
    with transaction(cfg.output, study=cfg.study, config_text=cfg.text) as f:
        group = f.create_group("spectra").create_group("e1")
        for n in outputs:
            noise = rng.standard_normal(FREQ_7DOF.size) + 1j * rng.standard_normal(FREQ_7DOF.size)
            h = expected[n] + ERROR * np.abs(H[n]) / np.sqrt(2) * noise
            frf = FRF(FREQ_7DOF, h, "1", np.full(len(FREQ_7DOF), 0.99),
                      np.full(len(FREQ_7DOF), ERROR), 20, psd)
            write_tree(group.create_group(n), frf.to_tree())
    pipeline.fit(path)
    return path, change


def test_diagnose_finds_a_backrest_link_at_the_trunk_of_the_7dof_model(study, tmp_path):
    """A fore-aft spring-damper between the trunk and the moving seat back (k 1e4 N/m,
    c 500 N s/m: the responses change by up to 27, 16, 7 and 5 %): diagnose names the
    link at the trunk first, significant, with about the true stiffness, and the config
    it writes holds the link to the base along x."""
    path, change = _seven_dof_study(study, BACKREST)
    assert 0.05 <= min(change) and max(change) <= 0.30, change
    written = tmp_path / "suggested.yaml"
    out = pipeline.diagnose(path, write_config=written)
    top = out["suggestions"][0]
    assert (top["effect"], top["at"]) == ("link", "trunk"), out["suggestions"][:3]
    assert top["significant"] and top["delta_bic"] < -10
    assert top["params"]["k_l_trunk"] == pytest.approx(BACKREST["k"], rel=0.15)
    (entry,) = yaml.safe_load(written.read_text())["model"]["effects"]
    assert {k: entry[k] for k in ("effect", "at", "to", "direction")} == {
        "effect": "link", "at": "trunk", "to": "base", "direction": "x"}


# an oblique mass at the head (the benchmark's vertical 7-DOF study 10, 1-15 Hz here):
# 143 deg from +x towards +z, 2 kg at 3.6 Hz
OBLIQUE = {"effect": "attached_mass", "at": "head", "f0_hz": 3.6, "mass_kg": 2.0,
           "zeta": 0.1, "direction": 2.5}


def test_diagnose_finds_an_oblique_mass_at_the_head_and_its_direction(study):
    """A mass on a spring moving at 143 deg at the head: fixed to the excitation axis, no
    attached mass could stand in for it (a link at the trunk was named), and a stiffness
    range set by a first guess at another frequency held it out of reach. diagnose names
    it at the head, with its resonance, mass and direction (mod pi)."""
    path, change = _seven_dof_study(study, OBLIQUE)
    assert 0.05 <= max(change) <= 0.30, change
    out = pipeline.diagnose(path)
    top = out["suggestions"][0]
    assert (top["effect"], top["at"]) == ("attached_mass", "head"), out["suggestions"][:3]
    assert top["significant"]
    p = top["params"]
    assert math.sqrt(p["k_a_head"] / p["m_a_head"]) / (2 * math.pi) == pytest.approx(3.6, rel=0.05)
    assert p["m_a_head"] == pytest.approx(2.0, rel=0.15)
    assert abs(math.remainder(p["th_a_head"] - 2.5, math.pi)) < 0.1
