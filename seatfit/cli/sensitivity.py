"""``seatfit sensitivity CONFIG``: the parameter sensitivity matrix P (7-DOF study eq. 27).

Thin: :func:`seatfit.stages.sensitivity.sensitivity_for_config` reads the config (and a
stored fit) and computes P; the command prints it. Errors a user can act on print
``error: <message>`` and exit 1 (:mod:`.errors`).
"""

from __future__ import annotations

import json

import click

from ..stages.sensitivity import sensitivity_for_config
from . import text
from .errors import one_line_errors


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
