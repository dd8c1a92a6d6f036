"""Model descriptions: loading, validation messages, extends, transformations, YAML."""

import textwrap

import pytest
import yaml

from seatfit.errors import ModelError
from seatfit.models.mechanism import build
from seatfit.models.spec import catalog_names, load_model, spec_from_dict

EXPECTED = {"vertical-sdof", "lateral-3dof-A", "lateral-3dof-B", "lateral-3dof-C",
            "lateral-3dof-D", "foreaft-sdof", "foreaft-A", "foreaft-B", "foreaft-C"}


def base_dict():
    return load_model("lateral-3dof-B").to_dict()


def test_catalog_lists_the_papers_models():
    assert EXPECTED <= set(catalog_names())


def test_every_catalog_yaml_cites_its_source():
    from seatfit.models.spec import CATALOG_DIR
    for name in catalog_names():
        text = (CATALOG_DIR / f"{name}.yaml").read_text()
        assert "Source" in text and ("Table" in text or "seeds" in text), name


def test_alias_and_path_load_the_same_model(tmp_path):
    by_name = load_model("lateral-3dof-B")
    assert load_model("lat-B") == by_name
    path = tmp_path / "mine.yaml"
    path.write_text(by_name.to_yaml())
    assert load_model(path).to_dict() == by_name.to_dict()


def test_lateral_parameters_carry_table3_values_and_units():
    p = load_model("lateral-3dof-B").parameters
    assert list(p) == ["m_f", "m1", "m2", "m3", "k1", "c1", "k2", "c2", "k3", "c3"]
    assert p["k1"].value == 25090 and p["k1"].units == "N/m"
    assert p["m_f"].bounds == (0.0, 40.0)


@pytest.mark.parametrize("mutate, message", [
    (lambda d: d["elements"].append({"type": "spring", "between": ["m1", "m2"], "k": "k2"}),
     "elements[3].type: unknown element type 'spring'"),
    (lambda d: d["elements"][0].update(k="k9"), "elements[0].k: undefined parameter 'k9'"),
    (lambda d: d["elements"][0].update(between=["base", "m9"]),
     "elements[0].between: undefined body or point 'm9'"),
    (lambda d: d["parameters"].update(k9={"value": 1, "bounds": [0, 2], "units": "N/m"}),
     "parameters.k9: unused parameter"),
    (lambda d: d.update(coordinates=["y1", "y2", "y3", "y4"]),
     "coordinates.y4: no body uses this coordinate"),
    (lambda d: d["parameters"]["k1"].update(bounds=[5, 1]),
     "parameters.k1.bounds: needs low < high, got [5, 1]; give them in increasing order"),
    (lambda d: d["parameters"]["k1"].update(bounds=[25090, 25090]),
     "parameters.k1.bounds: needs low < high, got [25090, 25090]; for a fixed value give "
     "vary: false with bounds around it"),
    (lambda d: d["parameters"]["k1"].update(value=1e9), "outside bounds"),
    (lambda d: d["outputs"].update(bad={"kind": "transmissibility", "body": "m7"}),
     "outputs.bad.body: undefined body or point 'm7'"),
    (lambda d: d.update(colour="red"), "colour: unknown key"),
    (lambda d: d.update(paramters={}), "paramters: unknown key (did you mean 'parameters'?)"),
    (lambda d: d["elements"].append({"type": "spring_damper", "between": ["base", "frame"],
                                     "k": "k1"}), "both ends (base, frame) are prescribed"),
])
def test_invalid_models_name_file_and_key(tmp_path, mutate, message):
    data = base_dict()
    mutate(data)
    path = tmp_path / "broken.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ModelError, match="broken.yaml") as info:
        load_model(path)
    assert message in str(info.value)
    assert "\n" not in str(info.value)


def test_all_problems_reported_at_once():
    data = base_dict()
    data["elements"][0]["k"] = "kx"
    data["elements"][1]["c"] = "cx"
    with pytest.raises(ModelError) as info:
        spec_from_dict(data, where="two.yaml")
    assert "'kx'" in str(info.value) and "'cx'" in str(info.value)


def test_unknown_model_lists_catalog():
    with pytest.raises(ModelError, match="lateral-3dof-B"):
        load_model("no-such-model")


def test_extends_merges_and_detects_cycles(tmp_path):
    (tmp_path / "child.yaml").write_text(textwrap.dedent("""\
        name: child
        extends: lateral-3dof-B
        bodies:
          m4: {mass: m4, position: y4}
        coordinates: [y4]
        elements:
          - {type: spring_damper, between: [m3, m4], k: k4, c: c4}
        parameters:
          m4: {value: 2.0, bounds: [0, 10], units: kg}
          k4: {value: 1000, bounds: [0, 1.0e5], units: N/m}
          c4: {value: 5, bounds: [0, 100], units: N s/m}
          k1: {value: 30000, bounds: [0, 100000], units: N/m}
        """))
    child = load_model(tmp_path / "child.yaml")
    assert child.coordinate_names == ("y1", "y2", "y3", "y4")
    assert child.parameters["k1"].value == 30000
    assert child.aliases == ()
    assert len(build(child).modes()) == 4
    (tmp_path / "a.yaml").write_text("name: a\nextends: b.yaml\n")
    (tmp_path / "b.yaml").write_text("name: b\nextends: a.yaml\n")
    with pytest.raises(ModelError, match="extends cycle: a extends b extends a"):
        load_model(tmp_path / "a.yaml")


def test_extend_returns_new_spec_and_leaves_original():
    spec = load_model("lateral-3dof-B")
    bigger = spec.extend(
        bodies={"seat": {"mass": "m_s", "position": "y_s"}}, coordinates=["y_s"],
        elements=[{"type": "spring_damper", "name": "cushion", "between": ["base", "seat"],
                   "k": "k_s", "c": "c_s"}],
        parameters={"m_s": {"value": 3, "bounds": [0, 10], "units": "kg"},
                    "k_s": {"value": 2e5, "bounds": [0, 1e6], "units": "N/m"},
                    "c_s": {"value": 50, "bounds": [0, 500], "units": "N s/m"}})
    assert "seat" in bigger.bodies and "seat" not in spec.bodies
    assert bigger.element("cushion").k == "k_s"
    with pytest.raises(TypeError):
        spec.parameters["k1"] = None
    with pytest.raises(ModelError, match="unused parameter"):
        spec.extend(parameters={"k9": {"value": 1, "bounds": [0, 2], "units": "N/m"}})


def test_remove_and_replace_element_and_values():
    spec = load_model("lateral-3dof-A")
    b_like = spec.remove(elements=["steering"], parameters=["k4", "c4"])
    assert [e.key for e in b_like.elements] == ["k1", "k2", "k3"]
    named = spec.replace_element("k1", name="cushion")
    assert named.element("cushion").k == "k1"
    with pytest.raises(ModelError, match="parameters.c1: unused parameter"):
        spec.replace_element("k1", c="c2")
    assert spec.with_values({"k1": 1234.0}).parameters["k1"].value == 1234.0
    with pytest.raises(ModelError, match="unknown parameters"):
        spec.with_values({"nope": 1.0})


def test_to_yaml_round_trips():
    for name in catalog_names():
        spec = load_model(name)
        again = spec_from_dict(yaml.safe_load(spec.to_yaml()), where=spec.where)
        assert again == spec
