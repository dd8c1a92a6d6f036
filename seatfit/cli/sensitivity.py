"""``seatfit sensitivity CONFIG``: the parameter sensitivity matrix P (7-DOF study eq. 27).

Thin: :func:`sensitivity_for_config` reads the config (and a stored fit), calls
:func:`seatfit.fit.sensitivity.sensitivity_matrix`, and the command prints the result.
Without ``--fit`` the nominal values are the model's defaults with the config's
``model.initial`` and ``model.fixed`` applied; with ``--fit ID`` they are the values
stored under ``/fits/ID/params``. The perturbed parameters are those the fit varies.
The outputs examined are the model outputs of the config's fit targets (``--output``
overrides). Errors a user can act on print ``error: <message>`` and exit 1 (:mod:`.errors`).
"""

from __future__ import annotations

import json
from pathlib import Path

import click

from seatfit.config import load_config
from seatfit.errors import FitError
from seatfit.fit.plan import model_names, targets
from seatfit.fit.problem import parameter_set
from seatfit.fit.sensitivity import (
    DEFAULT_BAND_HZ,
    Sensitivity,
    fit_parameters,
    sensitivity_grid,
    sensitivity_matrix,
)
from seatfit.io.store import read_group
from seatfit.models.mechanism import build
from seatfit.models.spec import load_model

from . import text
from .errors import one_line_errors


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
        tree = read_group(path, f"fits/{fit_id}", f"has no fit '{fit_id}'; see the fit ids "
                          "that 'seatfit fit' printed (or h5ls the store's /fits)")
        fitted_model = str(tree.get("_attrs", {}).get("model", ""))
        specs = [load_model(n) for n in names]
        chosen = [s for s in specs if s.name == fitted_model]
        spec = chosen[0] if chosen else load_model(fitted_model)
        values = fit_parameters(tree)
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


@click.command("sensitivity")
@click.argument("config", type=click.Path(dir_okay=False))
@click.option("--fit", "fit_id", help="Fit id in the store (/fits/ID); default: the model's "
              "values with the config's model.initial and model.fixed.")
@click.option("--step", type=float, default=0.3, show_default=True,
              help="Relative perturbation alpha (0.3 = +/-30 %, the study's).")
@click.option("--output", "outputs", help="Model outputs, comma-separated (default: the "
              "outputs of the config's fit targets).")
@click.option("--model", help="Model name, alias or path (default: the config's).")
@click.option("--store", type=click.Path(dir_okay=False), help="Results store (default: the "
              "config's output).")
@click.option("--resonance", type=click.Choice(["peaks", "modes"]), default="peaks",
              show_default=True, help="f1, f2 from the maxima of |T| or from the coupled modes.")
@click.option("--threshold", type=float, default=0.2, show_default=True,
              help="Score from which a parameter counts as most sensitive.")
@click.option("--json", "as_json", is_flag=True, help="Print the matrices as JSON.")
@one_line_errors
def sensitivity_command(config, fit_id, step, outputs, model, store, resonance, threshold,
                        as_json):
    """Sensitivity matrix P of the resonance frequencies and peak magnitude (eq. 27)."""
    result, context = sensitivity_for_config(config, fit_id, step, outputs, model, store,
                                             resonance)
    if as_json:
        click.echo(json.dumps({**context, **result.to_dict(threshold)}, indent=2))
        return
    click.echo(text.sensitivity(result, context, threshold))
