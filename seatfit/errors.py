"""Errors a user can act on.

Every message names the file, column, row or config key at fault and says what to do.
The CLI prints ``error: <message>`` and exits 1; ``--verbose`` shows the traceback.
"""


class SeatfitError(Exception):
    """Base class of every error seatfit raises for bad input or a bad state."""


class ConfigError(SeatfitError, ValueError):
    """The study config (YAML) is invalid."""


class DataError(SeatfitError, ValueError):
    """A raw log or the data in it cannot be used."""


class StoreError(SeatfitError):
    """The HDF5 results store is missing, unreadable or belongs to another study."""


class ModelError(SeatfitError, ValueError):
    """A model description (YAML) is invalid, or a model cannot be evaluated."""


class FitError(SeatfitError, ValueError):
    """A fit is misconfigured or cannot proceed."""


class OptionError(SeatfitError, ValueError):
    """A command-line option that does not apply to this study; the CLI shows it as a
    usage error (exit 2)."""
