"""Effects as spec transformations: what each adds, and that it can be taken away again."""

import numpy as np
import pytest

from seatfit.effects import EFFECTS, apply_effects, parse_effect
from seatfit.errors import ConfigError
from seatfit.models.mechanism import build
from seatfit.models.spec import load_model


def test_parse_effect_reads_the_cli_form():
    assert parse_effect("attached_mass:at=base,f0_hz=22") == {
        "effect": "attached_mass", "at": "base", "f0_hz": 22.0}
    with pytest.raises(ConfigError, match="expected NAME:key=value"):
        parse_effect("link:at")


def test_attached_mass_adds_its_resonance_and_removing_it_restores_the_model():
    base = load_model("lateral-3dof-B")
    spec = apply_effects(base, [{"effect": "attached_mass", "at": "base", "f0_hz": 9.0,
                                 "mass_kg": 2.0, "zeta": 0.0}])
    assert any(abs(f - 9.0) < 1e-9 for f, _ in build(spec).modes())   # uncoupled at the base
    back = spec.remove(elements=["k_a_base"], bodies=["ma_base"], coordinates=["y_a_base"],
                       parameters=["m_a_base", "k_a_base", "c_a_base"])
    expected = base.to_dict()
    expected.pop("aliases")                 # a derived spec is no catalog entry
    assert back.to_dict() == expected


def test_an_attached_mass_reaches_every_resonance_of_its_range():
    """f0_range_hz: the stiffness's box holds k = m (2 pi f)^2 of every f in the range at
    the guessed mass, so an attached mass at the range's ends has its resonance there."""
    base = load_model("lateral-3dof-B")
    effect = {"effect": "attached_mass", "at": "base", "f0_hz": 9.0, "mass_kg": 2.0,
              "zeta": 0.0}
    narrow = apply_effects(base, [effect]).parameters["k_a_base"].bounds
    spec = apply_effects(base, [{**effect, "f0_range_hz": [0.4, 15.0]}])
    lo, hi = spec.parameters["k_a_base"].bounds
    for f in (0.4, 15.0):
        k = 2.0 * (2 * np.pi * f) ** 2
        assert lo < k < hi
        model = build(spec)
        values = {**{n: p.value for n, p in spec.parameters.items()}, "k_a_base": k}
        assert any(abs(fm - f) < 1e-9 * f for fm, _ in model.modes(values))
    assert narrow[0] > 2.0 * (2 * np.pi * 0.4) ** 2          # out of reach without it
    assert spec.parameters["k_a_base"].value == pytest.approx(2.0 * (2 * np.pi * 9.0) ** 2)
    with pytest.raises(ConfigError, match="f0_range_hz needs 0 < lo <= hi"):
        apply_effects(base, [{**effect, "f0_range_hz": [5.0, 1.0]}])


def test_rigid_mass_adds_a_constant_to_the_apparent_mass():
    base = build(load_model("lateral-3dof-B"))
    spec = apply_effects(load_model("lateral-3dof-B"), [{"effect": "rigid_mass", "mass_kg": 6.0}])
    f = np.linspace(0.5, 10, 20)
    diff = build(spec).frf(f)["apparent_mass"] - base.frf(f)["apparent_mass"]
    np.testing.assert_allclose(diff, 6.0, rtol=1e-10)


def test_gravity_softens_the_seated_upper_body():
    spec = load_model("vertical-7dof")

    def first_resonance(s):
        return min(f for f, _ in build(s).modes() if f > 0)
    f_with = first_resonance(apply_effects(spec, [{"effect": "gravity"}]))
    assert f_with < first_resonance(spec)
    with pytest.raises(ConfigError, match="needs a planar model"):
        apply_effects(load_model("lateral-3dof-B"), [{"effect": "gravity"}])


def test_unknown_effect_or_place_names_the_choices():
    spec = load_model("lateral-3dof-B")
    with pytest.raises(ConfigError, match="unknown effect 'atached_mass' \\(did you mean 'attached_mass'"):
        apply_effects(spec, [{"effect": "atached_mass", "at": "base"}])
    with pytest.raises(ConfigError, match="is not an element"):
        apply_effects(spec, [{"effect": "softening", "at": "k9"}])
    assert set(EFFECTS) == {"attached_mass", "link", "rigid_mass", "softening", "delay",
                            "hysteretic_damping", "gravity"}
