"""``seatfit simulate``: synthetic raw logs and a study config from a model.

Thin: parse options, call :func:`seatfit.stages.simulate.simulate_study`, print. Problems
raise :class:`~seatfit.errors.SeatfitError` subclasses (``error: ...``, exit 1).
"""

from __future__ import annotations

import json
from pathlib import Path

import click

from seatfit.models.spec import load_model
from seatfit.effects import apply_effects, parse_effect
from seatfit.simulate.modify import parse_set
from seatfit.simulate.signals import SimulationError
from seatfit.stages.simulate import relative_model_path, simulate_study

from .errors import stage_command


def _numbers(text: str, what: str, count: int | None = None) -> list[float]:
    try:
        values = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise SimulationError(f"{what} {text!r}: expected comma-separated numbers") from None
    if not values or (count is not None and len(values) != count):
        raise SimulationError(f"{what} {text!r}: expected {count or 'one or more'} "
                              "comma-separated numbers")
    return values


@click.command("simulate")
@click.argument("model")
@click.option("--set", "set_values", multiple=True, metavar="NAME=VALUE",
              help="Parameter value of the true model (repeatable), SI units.")
@click.option("--effect", "effects", multiple=True, metavar="SPEC",
              help="Add an effect to the truth, e.g. attached_mass:at=base,mass=4,f0_hz=7 "
                   "(also link:at=m2,k=2000,c=50 and softening:at=k1,kn=5e6); repeatable.")
@click.option("--magnitudes", default="0.3,0.98,1.92", show_default=True,
              help="Unweighted rms base accelerations, m/s^2, comma-separated.")
@click.option("--duration", type=float, default=65.0, show_default=True,
              help="Seconds per session.")
@click.option("--subjects", type=int, default=1, show_default=True)
@click.option("--spread", type=float, default=0.03, show_default=True,
              help="Relative subject-to-subject spread of the parameters.")
@click.option("--band", default="0.2,30", show_default=True,
              help="Flat band of the random excitation, Hz (low,high).")
@click.option("--seed", type=int, default=0, show_default=True)
@click.option("--out", "out_dir", required=True, type=click.Path(file_okay=False),
              help="Folder for study.yaml, truth.yaml and data/.")
@click.option("--json", "as_json", is_flag=True, help="Print the sessions as JSON.")
@stage_command
def simulate_command(model, set_values, effects, magnitudes, duration, subjects, spread,
                     band, seed, out_dir, as_json, quiet):
    """Simulate MODEL (catalog name or YAML path) and write raw logs and study.yaml."""
    if subjects < 1:
        raise SimulationError(f"--subjects {subjects}: need at least 1")
    spec = load_model(model)
    spec = apply_effects(spec, [parse_effect(t) for t in effects], where="--effect")
    values = parse_set(set_values)
    if values:
        spec = spec.with_values(values)
    lo, hi = _numbers(band, "--band", 2)
    out = Path(out_dir)
    files = simulate_study(spec, out, magnitudes=_numbers(magnitudes, "--magnitudes"),
                           duration_s=duration, subjects=subjects, seed=seed,
                           subject_spread=spread, excitation_band_hz=(lo, hi),
                           model_name=relative_model_path(model, out))
    if as_json:
        click.echo(json.dumps({"config": str(files.config), "sessions": [
            {"id": s.id, "subject": s.subject, "magnitude": s.magnitude, "logs": s.logs}
            for s in files.sessions]}, indent=2))
    elif not quiet:
        click.echo(f"wrote {len(files.sessions)} sessions to {out / 'data'}")
        click.echo(f"wrote {files.config} (model: {files.model}) and {out / 'truth.yaml'}")
