"""The one-line error convention every command shares, and --quiet/--verbose.

Errors a user can act on (SeatfitError, OSError) print ``error: <message>`` on stderr
and exit 1, with the traceback only under ``--verbose``. Usage errors exit 2 (click).
"""

from __future__ import annotations

import functools
import sys
import traceback

import click

from ..errors import OptionError, SeatfitError


def one_line_errors(fn):
    """Add --verbose and turn SeatfitError (and OSError) into a one-line error, exit 1."""

    @click.option("--verbose", is_flag=True, help="Show the full traceback on errors.")
    @functools.wraps(fn)
    def wrapper(*args, verbose: bool, **kwargs):
        try:
            return fn(*args, **kwargs)
        except OptionError as exc:
            raise click.UsageError(str(exc)) from None
        except SeatfitError as exc:
            if verbose:
                traceback.print_exc()
            click.echo(f"error: {exc}", err=True)
            sys.exit(1)
        except OSError as exc:
            if verbose:
                traceback.print_exc()
            click.echo(f"error: {exc.filename or ''}: {exc.strerror or exc}; check the path "
                       "and its permissions", err=True)
            sys.exit(1)

    return wrapper


def stage_command(fn):
    """Add --quiet/--verbose and turn SeatfitError into a one-line error, exit 1."""
    return one_line_errors(
        click.option("--quiet", is_flag=True,
                     help="Print nothing but errors (and --json output).")(fn))
