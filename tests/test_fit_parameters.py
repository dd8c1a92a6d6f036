"""Parameters: bounds and values are checked, never repaired."""

import math

import numpy as np
import pytest

from seatfit.errors import FitError
from seatfit.fit.parameters import Parameter, ParameterSet, choice_error

SPEC = {
    "m_f": {"value": 15, "bounds": [0, 40], "units": "kg"},
    "k1": {"value": 2.0e4, "bounds": [1.0e3, 1.0e5], "units": "N/m"},
    "c1": {"value": 500, "bounds": [10, 4000], "units": "N s/m"},
}


def test_parameter_holds_value_bounds_units():
    p = Parameter("k1", 2e4, 1e3, 1e5, units="N/m")
    assert (p.value, p.bounds, p.units, p.vary) == (2e4, (1e3, 1e5), "N/m", True)


@pytest.mark.parametrize("lo, hi, todo", [(1e5, 1e3, "give them in increasing order"),
                                          (1e3, 1e3, "for a fixed value give vary: false")])
def test_reversed_or_empty_bounds_are_an_error(lo, hi, todo):
    with pytest.raises(FitError, match=f"parameter k1 bounds: needs low < high, got .*; {todo}"):
        Parameter("k1", 2e4, lo, hi)


def test_value_outside_bounds_is_an_error_not_clamped():
    with pytest.raises(FitError, match=r"k1.*outside its bounds \[1000, 100000\]"):
        Parameter("k1", 2e5, 1e3, 1e5)


def test_from_spec_orders_varying_parameters_and_vectors():
    ps = ParameterSet.from_spec(SPEC)
    assert ps.names == ("m_f", "k1", "c1")
    np.testing.assert_array_equal(ps.x0, [15, 2e4, 500])
    np.testing.assert_array_equal(ps.lower, [0, 1e3, 10])
    np.testing.assert_array_equal(ps.upper, [40, 1e5, 4000])
    assert ps.units == ("kg", "N/m", "N s/m")


def test_apply_config_fixes_and_rebounds():
    ps = ParameterSet.from_spec(SPEC).apply_config(fixed={"m_f": 20.8}, bounds={"k1": [5e3, 5e4]})
    assert ps.names == ("k1", "c1")
    assert ps["m_f"].value == 20.8 and not ps["m_f"].vary
    assert ps["k1"].bounds == (5e3, 5e4)
    assert ps.full([3e4, 600]) == {"m_f": 20.8, "k1": 3e4, "c1": 600.0}
    names, P = ps.full_matrix(np.array([[3e4, 600], [4e4, 700]]))
    assert names == ("m_f", "k1", "c1")
    np.testing.assert_array_equal(P, [[20.8, 3e4, 600], [20.8, 4e4, 700]])


def test_config_bounds_reversed_name_the_key():
    with pytest.raises(FitError, match=r"model\.bounds\.k1: needs low < high, got \[50000, 5000\]"):
        ParameterSet.from_spec(SPEC).apply_config(bounds={"k1": [5e4, 5e3]})
    with pytest.raises(FitError, match=r"model\.bounds\.k1: .*; for a fixed value give model\.fixed\.k1"):
        ParameterSet.from_spec(SPEC).apply_config(bounds={"k1": [2e4, 2e4]})


def test_config_bounds_that_exclude_the_value_are_an_error():
    with pytest.raises(FitError, match=r"model\.bounds\.k1.*value=20000 lies outside"):
        ParameterSet.from_spec(SPEC).apply_config(bounds={"k1": [3e4, 5e4]})


def test_fixed_value_outside_bounds_is_an_error():
    with pytest.raises(FitError, match=r"model\.fixed\.m_f.*outside"):
        ParameterSet.from_spec(SPEC).apply_config(fixed={"m_f": 50})


def test_unknown_parameter_in_config_lists_valid_with_closest():
    with pytest.raises(FitError) as e:
        ParameterSet.from_spec(SPEC).apply_config(fixed={"k_1": 1e4})
    msg = str(e.value)
    assert "\n" not in msg
    assert "model.fixed" in msg and "'k_1'" in msg and "c1, k1, m_f" in msg and "closest: 'k1'" in msg


def test_with_values_checks_bounds():
    ps = ParameterSet.from_spec(SPEC)
    assert ps.with_values([10, 3e4, 100])["k1"].value == 3e4
    with pytest.raises(FitError, match="outside"):
        ps.with_values([10, 3e5, 100])


def test_unbounded_side_allowed_with_none():
    ps = ParameterSet.from_spec({"c": {"value": -50, "bounds": [None, 4000]}})
    assert ps["c"].lo == -math.inf and ps["c"].hi == 4000


def test_choice_error_is_one_line_with_closest():
    e = choice_error("fit.optimizer", "gradeint", ["ga", "gradient", "hom"], "optimizer")
    assert isinstance(e, FitError) and isinstance(e, ValueError)
    assert str(e) == "fit.optimizer: unknown optimizer 'gradeint'; valid: ga, gradient, hom (closest: 'gradient')"
