"""The sensitivity stage: the parameter sensitivity matrix P (7-DOF study eq. 27) of a
config's model, or of a stored fit.

Without a fit id the nominal values are the model's defaults with the config's
``model.initial`` and ``model.fixed`` applied; with one they are the fit's stored
estimates. The perturbed parameters are those the fit varies. The outputs examined are
the model outputs of the config's fit targets (``outputs`` overrides).
"""

from __future__ import annotations

from pathlib import Path

from ..config import load_config
from ..errors import FitError
from ..fit.plan import model_names, targets
from ..fit.problem import parameter_set
from ..fit.sensitivity import DEFAULT_BAND_HZ, Sensitivity, sensitivity_grid, sensitivity_matrix
from ..models.mechanism import build
from ..models.spec import load_model
from .records import read_fit


def sensitivity_for_config(config_path, fit_id: str | None = None, step: float = 0.3,
                           outputs: str | None = None, model: str | None = None,
                           store: str | Path | None = None, resonance: str = "peaks"
                           ) -> tuple[Sensitivity, dict]:
    """P for the config's model (or a stored fit); returns (Sensitivity, context).

    ``context`` holds ``model``, ``source`` ("defaults" or "fit <id>") and ``band_hz``.
    """
    cfg = load_config(config_path)
    names = model_names(cfg, model)
    values = None
    source = "defaults"
    if fit_id is not None:
        path = Path(store) if store is not None else cfg.output
        fit = read_fit(path, fit_id)
        specs = [load_model(n) for n in names]
        chosen = [s for s in specs if s.name == fit.model]
        spec = chosen[0] if chosen else load_model(fit.model)
        values = fit.values
        if not values:
            raise FitError(f"--fit {fit_id}: the stored fit has no parameter table; refit it")
        source = f"fit {fit_id}"
    else:
        spec = load_model(names[0])
    lin = build(spec)
    if values is not None:
        unknown = sorted(set(values) - set(lin.param_names))
        if unknown:
            raise FitError(f"--fit {fit_id}: parameters {unknown} are not in model {spec.name}; "
                           "the fit used effects or another model version; refit it")
        params = parameter_set(lin, fixed={k: v for k, v in values.items()})
        vary = [n for n in lin.param_names if lin.spec.parameters[n].vary and
                n not in cfg.model.fixed]
    else:
        params = parameter_set(lin, cfg.model.fixed, cfg.model.bounds, cfg.model.initial)
        vary = list(params.names)
    nominal = params.full()
    if outputs:
        out_names = [o.strip() for o in outputs.split(",") if o.strip()]
    else:
        out_names = list(dict.fromkeys(out for _, out in targets(cfg, lin)))
    band = cfg.estimate.band_hz or DEFAULT_BAND_HZ
    result = sensitivity_matrix(lin, nominal, names=vary, outputs=out_names, step=step,
                                freq_hz=sensitivity_grid(band), resonance=resonance)
    return result, {"model": spec.name, "source": source, "band_hz": [float(b) for b in band]}
