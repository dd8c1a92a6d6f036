"""The randomised diagnose benchmark's studies (benchmarks/diagnose_problems.py and the
config bench_diagnose_random.py writes), without running diagnose: the vertical 7-DOF
family.

Studies: seed 0, the first study of each kind of the family, drawn in index order until
every kind was seen (the rule was fixed before the first run). Each is checked against
seatfit's own fit problem, planned from the written config and store: the data scatter
about the model with the hidden effect by the random error they state, and the effect
changes that model by the study's stated 5-30 %.
"""

import re
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))

from bench_diagnose_random import write_study                         # noqa: E402
from diagnose_problems import (FAMILIES, VISIBLE, draw, link_agrees,   # noqa: E402
                               places)
from seatfit.config import load_config                                # noqa: E402
from seatfit.effects import apply_effects                             # noqa: E402
from seatfit.fit.budget import resolution_error                       # noqa: E402
from seatfit.fit.plan import plan                                     # noqa: E402
from seatfit.models.mechanism import build                            # noqa: E402
from seatfit.models.spec import load_model                            # noqa: E402
from seatfit.stages.records import read_spectra                       # noqa: E402

FAMILY = FAMILIES["vertical7"]
MAX_INDEX = 60


def _first_of_each_kind():
    seen = {}
    for i in range(MAX_INDEX):
        s = draw(0, i, "vertical7")
        kind = "none" if s.effect is None else s.effect["effect"]
        seen.setdefault(kind, s)
        if len(seen) == len(FAMILY.kinds):
            return seen
    raise AssertionError(f"kinds {set(FAMILY.kinds) - set(seen)} not drawn in {MAX_INDEX}")


@pytest.fixture(scope="module")
def studies():
    return _first_of_each_kind()


def test_each_kind_is_drawn_visible_but_modest_with_a_label_diagnose_can_name(studies):
    spec = load_model(FAMILY.model)
    where = places(spec, FAMILY)
    outputs = {q.output: q.model_output for q in FAMILY.quantities}
    for kind, s in studies.items():
        if kind == "none":
            assert s.hidden == "none" and s.change == 0.0
            continue
        assert VISIBLE[0] <= s.change <= VISIBLE[1]
        effect, at = re.fullmatch(r"(\w+) at (\w+)", s.hidden).groups()
        assert effect == kind
        place = {k: s.effect[k] for k in ("at", "to", "direction") if k in s.effect
                 and (k != "direction" or kind == "link")}
        assert place in where[kind]
        # diagnose names a delay on a transmissibility's response channel by its output
        assert at == (outputs[s.effect["at"]] if kind == "delay" else s.effect["at"])
        assert set(s.noise) == {q.name for q in FAMILY.quantities}
        assert all(0.005 <= e <= 0.02 for e in s.noise.values())


def test_the_written_config_models_the_data_and_the_stated_change(studies, tmp_path):
    """Through the fit problem of the written config (its channels resolve the delay,
    its sessions' input spectra linearise the softening, its segment gives the lines):
    the data's residuals about the model with the effect at the truth, once the Welch
    window's expected blurring of that model is taken out
    (``fit.budget.resolution_error``; the blurring itself is checked against scipy's
    Welch estimate in test_diagnose_judged.py), have mean |r|^2 = 2 (real and imaginary
    parts of unit variance; 900-2900 lines: sd <= 0.07), and the blurring exceeds half a
    random error somewhere. Drawn as first drawn (``welch=False``: the model's own
    responses), the same residuals have mean 2 as they are, and the effect moves the top
    session's quantities from the base model by the study's change."""
    base_model = build(FAMILY.model)
    spec = load_model(FAMILY.model)
    for kind, welch in studies.items():
        for s in (welch, draw(0, welch.index, "vertical7", welch=False)):
            folder = tmp_path / f"{kind}-{s.segment_s}"
            folder.mkdir()
            cfg = load_config(write_study(s, folder))
            spectra = read_spectra(cfg.output)
            model = build(apply_effects(spec, [s.effect] if s.effect else []))
            starts = {"*": dict(s.truth)}
            r2, raw, blur, changes = [], [], [], []
            for (unit, p), (_, b) in zip(plan(cfg, spectra, model, starts=starts),
                                         plan(cfg, spectra, base_model, starts=starts)):
                hs = p.responses(p.x0[None, :])
                hb = b.responses(b.x0[None, :])
                errors = resolution_error(p, p.x0, "hann")
                for m, h, h0, error in zip(p.measured, hs, hb, errors):
                    sd = s.noise[m.quantity] * np.abs(h[0])
                    r2.append(np.abs((m.frf.H - error - h[0]) / sd) ** 2)
                    raw.append(np.abs((m.frf.H - h[0]) / sd) ** 2)
                    blur.append(np.abs(error) / sd)
                    if unit == "e3":
                        changes.append(np.max(np.abs(h[0] - h0[0]) / np.abs(h0[0])))
            if s is welch:
                assert 1.7 < np.mean(np.concatenate(r2)) < 2.3, kind
                assert s.segment_s != 8.0 and np.max(np.concatenate(blur)) > 0.5, kind
            else:
                assert 1.7 < np.mean(np.concatenate(raw)) < 2.3, kind
                assert max(changes) == pytest.approx(s.change, rel=1e-3, abs=1e-9), kind


def test_an_excluded_place_is_the_same_model_or_no_change():
    """The family leaves out a mass at the base (the base motion is prescribed: no
    transmissibility moves) and a link to ground across the excitation (the base does not
    move across it: the link to the base across it is the same model)."""
    spec = load_model(FAMILY.model)
    freq = np.arange(2, 161) * 0.125
    values = {n: p.value for n, p in spec.parameters.items()}

    def frf(effect):
        model = build(apply_effects(spec, [effect]))
        v = {**values, **{n: model.spec.parameters[n].value for n in model.param_names
                          if n not in values}}
        return model.frf(freq, v, outputs=FAMILY.outputs)

    base = build(spec).frf(freq, values, outputs=FAMILY.outputs)
    mass = frf({"effect": "attached_mass", "at": "base", "f0_hz": 5.0, "mass_kg": 5.0})
    for o in FAMILY.outputs:
        np.testing.assert_allclose(mass[o], base[o], rtol=1e-10)
    link = {"effect": "link", "at": "thigh", "direction": "x", "k": 5000.0, "c": 100.0}
    to_ground, to_base = frf({**link, "to": "ground"}), frf({**link, "to": "base"})
    for o in FAMILY.outputs:
        np.testing.assert_allclose(to_ground[o], to_base[o], rtol=1e-10)
        assert np.max(np.abs(to_base[o] / base[o] - 1)) > 0.01     # and it is a change


def test_a_link_agrees_by_body_end_and_direction():
    hidden = {"effect": "link", "at": "trunk", "to": "ground", "direction": "z"}
    assert link_agrees(hidden, {"to": "ground", "direction": "z"}, "z")
    assert not link_agrees(hidden, {"to": "base", "direction": "z"}, "z")
    assert not link_agrees(hidden, {"to": "base", "direction": "x"}, "z")
    across = {**hidden, "to": "base", "direction": "x"}
    assert link_agrees(across, {"to": "ground", "direction": "x"}, "z")   # the same model
    assert link_agrees({"effect": "link", "at": "m1"}, {"to": None, "direction": None}, None)


def test_the_place_oracle_fits_the_hidden_place_to_the_noiseless_truth(tmp_path):
    """identifiable.place_rival at the hidden effect's own place: the noiseless responses
    are that model's, so its fit (every parameter free, from the catalog start and the
    global strategy) must reach them, chi-square near 0; at the far end of the chain the
    same effect must not (a place mix-up would give both the same value). The study: seed
    0's first lateral study hiding a link at m1 (drawn in index order), its first session."""
    from dataclasses import replace
    from identifiable import place_rival
    from seatfit.diagnose.judge import AMBIGUOUS_DBIC
    study = next(s for s in (draw(0, i, "lateral") for i in range(MAX_INDEX))
                 if s.effect is not None and (s.effect["effect"], s.effect["at"]) == ("link", "m1"))
    first = next(iter(study.spectra))
    study = replace(study, spectra={first: study.spectra[first]},
                    clean={first: study.clean[first]})
    cfg = load_config(write_study(study, tmp_path))
    assert place_rival(cfg, study, {"effect": "link", "at": "m1"}) < 0.1
    assert place_rival(cfg, study, {"effect": "link", "at": "m3"}) > AMBIGUOUS_DBIC
