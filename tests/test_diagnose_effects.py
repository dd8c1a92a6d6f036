"""Each effect of the catalog hidden in synthetic lateral-3dof-B data (test_diagnose's
synthetic_study: three magnitudes, 1 % noise) is diagnosed first, significant, with its
key parameter. A file of its own: these are the suite's longest diagnoses, and the
suite's workers take a file each."""

import pytest

from seatfit import pipeline
from test_diagnose import CASES, synthetic_study


@pytest.mark.parametrize("case", sorted(CASES))
def test_each_effect_is_diagnosed_first_from_data_that_hold_it(study, case):
    effect, kn, expected = CASES[case]
    fixed = {"m_f": 12.9} if case == "rigid_mass" else None
    path = synthetic_study(study[0].parent, study, effect=effect, softening_kn=kn, fixed=fixed)
    out = pipeline.diagnose(path)
    top = out["suggestions"][0]
    assert (top["effect"], top["at"]) == expected, out["suggestions"][:3]
    assert top["significant"] and top["delta_bic"] < -10
    if kn:
        assert top["params"]["kn_k1"] == pytest.approx(kn, rel=0.2)
