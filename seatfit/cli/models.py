"""``seatfit models list|show``: the model catalog on the command line.

Thin: parse options, call :mod:`seatfit.models`, print. Model problems raise
:class:`~seatfit.errors.ModelError` (``error: ...``, exit 1, by :mod:`.errors`);
malformed options are click usage errors (exit 2).
"""

from __future__ import annotations

import json
import math

import click
import numpy as np

from seatfit.jsonable import finite
from seatfit.models.mechanism import build
from seatfit.models.spec import catalog_names, load_model

from . import text
from .errors import one_line_errors


def _parse_set(ctx, param, values) -> dict[str, float]:
    out = {}
    for item in values:
        name, sep, number = item.partition("=")
        if not sep or not name.strip():
            raise click.BadParameter(f"{item!r}: expected NAME=VALUE, e.g. k1=25090")
        try:
            out[name.strip()] = float(number)
        except ValueError:
            raise click.BadParameter(f"{item!r}: {number!r} is not a number") from None
    return out


def _parse_freq(ctx, param, value) -> np.ndarray | None:
    if value is None:
        return None
    parts = value.split(":")
    try:
        numbers = [float(p) for p in parts]
    except ValueError:
        raise click.BadParameter(f"{value!r}: expected START:STOP:STEP in Hz") from None
    if len(numbers) == 1:
        numbers = [numbers[0], numbers[0], 1.0]
    if len(numbers) != 3:
        raise click.BadParameter(f"{value!r}: expected START:STOP:STEP in Hz")
    start, stop, step = numbers
    if not (start > 0 and stop >= start and step > 0):
        raise click.BadParameter(f"{value!r}: need 0 < START <= STOP and STEP > 0")
    count = int(math.floor((stop - start) / step + 1e-9)) + 1
    return start + step * np.arange(count)


@click.group("models")
def models_group() -> None:
    """List and inspect model descriptions (catalog names, aliases or YAML paths)."""


@models_group.command("list")
@click.option("--json", "as_json", is_flag=True, help="Machine-readable output.")
def list_command(as_json: bool) -> None:
    """List the built-in models."""
    rows = []
    for name in catalog_names():
        spec = load_model(name)
        rows.append({"name": name, "aliases": list(spec.aliases),
                     "direction": spec.direction or f"plane {spec.plane}",
                     "n_dof": len(spec.coordinates), "description": spec.description})
    if as_json:
        click.echo(json.dumps(rows, indent=2))
        return
    click.echo(text.model_list(rows))


@models_group.command("show")
@click.argument("model")
@click.option("--set", "values", multiple=True, callback=_parse_set, metavar="NAME=VALUE",
              help="Override a parameter value (repeatable).")
@click.option("--modes", is_flag=True, help="Coupled damped natural frequencies and damping.")
@click.option("--uncoupled", is_flag=True, help="Per-mass (uncoupled) frequencies and damping.")
@click.option("--matrices", is_flag=True, help="Linearised M, C, K and base-input vectors.")
@click.option("--freq", callback=_parse_freq, metavar="START:STOP:STEP",
              help="Print the frequency responses at these frequencies (Hz).")
@click.option("--json", "as_json", is_flag=True, help="Machine-readable output.")
@one_line_errors
def show_command(model, values, modes, uncoupled, matrices, freq, as_json) -> None:
    """Show MODEL (a catalog name, alias or path to a model YAML)."""
    spec = load_model(model)
    if values:
        spec = spec.with_values(values)
    lin = build(spec)
    params = {name: p.value for name, p in spec.parameters.items()}
    out: dict = {"model": spec.name, "params": params}
    if modes:
        out["modes"] = [{"f_hz": f, "damping_ratio": finite(z)} for f, z in lin.modes()]
    if uncoupled:
        out["uncoupled_modes"] = [{"body": b, "f_hz": finite(f), "damping_ratio": finite(z)}
                                  for b, f, z in lin.uncoupled_modes()]
    if matrices:
        m = lin.matrices()
        out["matrices"] = {"coordinates": list(lin.coordinate_names),
                           **{k: getattr(m, k).tolist() for k in m._fields}}
    if freq is not None:
        frf = lin.frf(freq)
        out["frf"] = {"freq_hz": freq.tolist(), "outputs": {
            name: {"kind": lin.output_kind(name), "units": lin.output_units(name),
                   "real": frf[name].real.tolist(), "imag": frf[name].imag.tolist()}
            for name in lin.output_names}}
    if as_json:
        if not (modes or uncoupled or matrices or freq is not None):
            out["spec"] = spec.to_dict()
        click.echo(json.dumps(out, indent=2))
        return
    click.echo(text.model_show(spec, lin, out))

