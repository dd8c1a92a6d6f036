"""The command line: thin. Parse options, call one stage function, print.

One module per command group (:mod:`.stages`: estimate, fit, run, diagnose, exposure;
:mod:`.models`, :mod:`.report`, :mod:`.sensitivity`, :mod:`.simulate`, :mod:`.impact`,
:mod:`.export`); the one-line error
convention in :mod:`.errors`; every console table and text block in :mod:`.text`.

Errors a user can act on (SeatfitError) print ``error: <message>`` on stderr and exit 1,
with the traceback only under ``--verbose``. Usage errors exit 2 (click).
"""

from __future__ import annotations

from ..threads import prefer_one_blas_thread

prefer_one_blas_thread()        # before numpy loads (seatfit/threads.py says why)

import click  # noqa: E402

from .. import __version__  # noqa: E402
from .export import export_command
from .impact import impact_command
from .models import models_group
from .report import report_command
from .sensitivity import sensitivity_command
from .simulate import simulate_command
from .stages import diagnose, estimate, exposure, fit, run

__all__ = ["main"]


@click.group()
@click.version_option(__version__, prog_name="seatfit")
def main():
    """seatfit: raw vibration-test logs -> FRFs -> fitted biodynamic models."""


for command in (estimate, fit, run, diagnose, exposure, models_group, report_command,
                sensitivity_command, simulate_command, impact_command, export_command):
    main.add_command(command)
