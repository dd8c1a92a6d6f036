"""Config validation of the model and fit sections (structure; names are checked by the fit stage)."""

import numpy as np
import pytest

from conftest import write_config
from seatfit.config import load_config
from seatfit.errors import ConfigError
from seatfit.fit.plan import plan
from seatfit.models.mechanism import build
from seatfit.spectral.frf import FRF


def with_sections(study, model=None, fit=None):
    path, config = study
    if model is not None:
        config["model"] = model
    if fit is not None:
        config["fit"] = fit
    return write_config(path, config)


def test_model_and_fit_sections_are_parsed(study):
    path = with_sections(study, model={"name": "models/mine.yaml", "fixed": {"m_f": 12},
                                       "bounds": {"k1": [1e3, 1e5]},
                                       "linearisation": "envelope",
                                       "effects": [{"effect": "link", "at": "m2"}]},
                         fit={"targets": ["am", {"quantity": "torso", "output": "H3b"}],
                              "objective": "qe_complex", "optimizer": "nelder-mead",
                              "options": {"maxiter": 50}, "seed": 7, "per": "joint"})
    cfg = load_config(path)
    assert cfg.model.name == str(path.parent / "models" / "mine.yaml")
    assert cfg.model.fixed == {"m_f": 12.0} and cfg.model.bounds == {"k1": (1e3, 1e5)}
    assert cfg.model.linearisation == "envelope"
    assert [(t.quantity, t.output) for t in cfg.fit.targets] == [("am", None), ("torso", "H3b")]
    assert (cfg.fit.seed, cfg.fit.per, cfg.fit.options) == (7, "joint", {"maxiter": 50})


def test_the_fit_plan_carries_the_linearisation(study):
    model = build("lateral-3dof-B")
    for name, expected in ((None, "gaussian"), ("envelope", "envelope")):
        section = {"name": "lateral-3dof-B"} | ({"linearisation": name} if name else {})
        cfg = load_config(with_sections(study, model=section, fit={"targets": ["am"]}))
        f = np.linspace(1.0, 10.0, 10)
        spectra = {s.id: {"am": FRF(f, np.ones(10, complex), "kg")} for s in cfg.sessions}
        problems = plan(cfg, spectra, model)
        assert problems and all(p.linearisation == expected for _, p in problems)


def test_catalog_model_names_are_not_paths(study):
    cfg = load_config(with_sections(study, model={"name": "lateral-3dof-B"}))
    assert cfg.model.name == "lateral-3dof-B"


# a bad key or value in the model and fit sections: cases in tests/bad_inputs/configs/


def test_target_sets_are_parsed_and_exclusive_with_targets(study):
    cfg = load_config(with_sections(study, fit={"target_sets": [["am", "torso"], ["torso"]]}))
    assert [[t.quantity for t in ts] for ts in cfg.fit.target_sets] == [["am", "torso"], ["torso"]]
    with pytest.raises(ConfigError, match="give targets or target_sets, not both"):
        load_config(with_sections(study, fit={"targets": ["am"], "target_sets": [["am"]]}))
    with pytest.raises(ConfigError, match=r"fit.target_sets\[1\]\[0\]: 'tors' names no quantity"):
        load_config(with_sections(study, fit={"target_sets": [["am"], ["tors"]]}))


def test_report_problems_are_listed_with_the_others_at_load(study):
    path, config = study
    config["report"] = {"colour": "red", "cohort": {"exclude_outlier": True}}
    config["fit"] = {"targets": ["am"], "optimiser": "gradient"}
    with pytest.raises(ConfigError) as info:
        load_config(write_config(path, config))
    message = str(info.value)
    assert "3 problems in the config" in message and "\n" not in message
    for part in ("report.colour: unknown key",
                 "report.cohort.exclude_outlier: unknown key (did you mean 'exclude_outliers'?)",
                 "fit.optimiser: unknown key (did you mean 'optimizer'?)"):
        assert part in message


def test_the_report_section_is_parsed(study):
    path, config = study
    config["report"] = {"formats": "html, md", "coherence_min": 0.9,
                        "cohort": {"factor": 0.5, "cases": {"legs": ["k2"]}}}
    config["fit"] = {"targets": ["torso"]}
    report = load_config(write_config(path, config)).report
    assert (report.formats, report.coherence_min, report.fit_sections) == (("html", "md"), 0.9, True)
    assert report.cohort == {"quantity": "torso", "factor": 0.5, "cases": {"legs": ["k2"]}}
    del config["report"]
    default = load_config(with_sections(study, fit={"targets": ["am"]})).report
    assert (default.formats, default.cohort) == (None, {"quantity": "am"})
