"""``seatfit impact``: the pelvis-impact study, corridors to the model-comparison table."""

from __future__ import annotations

import json
import sys

import click

from . import text
from .errors import stage_command


@click.command("impact")
@click.argument("config", type=click.Path(dir_okay=False))
@click.option("--laws", help="Contact laws, comma-separated: MS,VG,HZ,HC,VO; effects chain with '+' "
                             "(HC+two_phase). Default: the config's impact.laws.")
@click.option("--fitted/--table2", "fitted", default=None,
              help="Fit each law to each mean curve, or use Table 2's regressions (default: impact.fit).")
@click.option("--store", type=click.Path(dir_okay=False), help="Results store (default: the config's output).")
@click.option("--figures", type=click.Path(file_okay=False),
              help="Write the force figures (corridor, mean and every law; 12 participants to an SVG) "
                   "and the comparison table into this directory.")
@click.option("--top", type=int, default=10, show_default=True, help="How many correlations to print.")
@click.option("--force", is_flag=True, help="Replace a store that belongs to another study.")
@click.option("--json", "as_json", is_flag=True, help="Print the summary as JSON.")
@stage_command
def impact_command(config, laws, fitted, store, figures, top, force, as_json, quiet):
    """Segment every trial, build each participant's corridor, evaluate the contact laws.

    Writes /impacts/<participant> and /impact_fits/<law>/<participant> to the store and
    prints the model-comparison table (mean ± SD across participants, %) and the
    strongest Pearson correlations of the errors with participant characteristics.
    """
    from ..stages.impact import run_impact      # numpy/scipy only when the command runs
    out = run_impact(config, store=store, laws=laws, fitted=fitted, figures=figures, force=force,
                     argv=sys.argv)
    if as_json:
        click.echo(json.dumps(out, indent=2))
        return
    if quiet:
        return
    click.echo(text.impact(out, top, figures))
