"""Fit parameters: a value with bounds, a vary flag and units (after lmfit's Parameter).

Bounds and units live on the parameter, never in the optimiser. A value outside its
bounds, or bounds with ``lo >= hi`` (:func:`seatfit.checks.bounds_problem`; a fixed
parameter has ``vary=False``), is an error (:class:`~seatfit.errors.FitError`); nothing
is ever clamped or swapped silently.

The config's ``model.fixed`` (parameter -> value) and ``model.bounds``
(parameter -> ``[lo, hi]``) are applied with :meth:`ParameterSet.apply_config`.

This module also holds :func:`choice_error`, the one-line "unknown name" message used
by every registry in :mod:`seatfit.fit` (objectives, optimisers, options).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, replace

import numpy as np

from seatfit.checks import FIXED, bounds_problem, close_match
from seatfit.errors import FitError

__all__ = ["Parameter", "ParameterSet", "choice_error"]


def choice_error(key: str, value: object, choices: Iterable[str], what: str = "name") -> FitError:
    """Build the one-line error for an unknown name.

    Parameters
    ----------
    key : str
        Config key at fault, e.g. ``"fit.optimizer"`` or ``"fit.options"``.
    value : object
        The name given.
    choices : iterable of str
        The valid names.
    what : str
        What the name is ("objective", "optimizer", "option", "parameter").

    Returns
    -------
    FitError
        ``"<key>: unknown <what> 'x'; valid: a, b, c (closest: 'b')"``.
    """
    choices = sorted(choices)
    close = close_match(value, choices)
    hint = f" (closest: {close!r})" if close is not None else ""
    return FitError(f"{key}: unknown {what} {value!r}; valid: {', '.join(choices)}{hint}")


def _as_float(key: str, value: object) -> float:
    if isinstance(value, bool):
        raise FitError(f"{key}={value!r} must be a number")
    try:
        out = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        raise FitError(f"{key}={value!r} must be a number") from None
    if math.isnan(out):
        raise FitError(f"{key} is NaN; give a number")
    return out


@dataclass(frozen=True)
class Parameter:
    """One model parameter.

    Parameters
    ----------
    name : str
        Parameter name as used in the model description (``k1``, ``c_T3``).
    value : float
        Current (or initial) value, SI units.
    lo, hi : float
        Bounds, ``lo < hi``; ``-inf``/``inf`` allowed (optimisers that need finite
        bounds say so).
    vary : bool
        ``False`` keeps the parameter at ``value`` during the fit.
    units : str
        Units for reports (``"N/m"``, ``"kg"``).
    key : str
        Where the parameter came from, used in error messages
        (e.g. ``"model.parameters.k1"``).

    Raises
    ------
    FitError
        If ``lo >= hi`` or ``value`` lies outside ``[lo, hi]``.
    """

    name: str
    value: float
    lo: float = -math.inf
    hi: float = math.inf
    vary: bool = True
    units: str = ""
    key: str = ""

    def __post_init__(self) -> None:
        where = self.key or f"parameter {self.name}"
        object.__setattr__(self, "value", _as_float(f"{where}.value", self.value))
        object.__setattr__(self, "lo", _as_float(f"{where}.bounds[0]", self.lo))
        object.__setattr__(self, "hi", _as_float(f"{where}.bounds[1]", self.hi))
        if not math.isfinite(self.value):
            raise FitError(f"{where}: value={self.value} must be finite")
        if problem := bounds_problem(self.lo, self.hi):
            raise FitError(f"{self.key}.bounds: {problem}" if self.key else
                           f"parameter {self.name} bounds: {problem}")
        if not self.lo <= self.value <= self.hi:
            raise FitError(
                f"{where}: value={self.value:g} lies outside its bounds "
                f"[{self.lo:g}, {self.hi:g}]; change the value or the bounds"
            )

    @property
    def bounds(self) -> tuple[float, float]:
        """``(lo, hi)``."""
        return (self.lo, self.hi)


class ParameterSet(Mapping[str, Parameter]):
    """An ordered, immutable collection of :class:`Parameter` keyed by name.

    The optimiser sees only the varying parameters, in order: :attr:`names`,
    :attr:`x0`, :attr:`lower`, :attr:`upper`. :meth:`full` maps a vector of varying
    values back to a ``{name: value}`` dict including the fixed parameters.
    """

    def __init__(self, parameters: Iterable[Parameter]):
        items: dict[str, Parameter] = {}
        for p in parameters:
            if not isinstance(p, Parameter):
                raise FitError(f"ParameterSet takes Parameter objects, got {type(p).__name__}")
            if p.name in items:
                raise FitError(f"parameter {p.name!r} is defined twice")
            items[p.name] = p
        self._items = items

    # -- construction -------------------------------------------------------------
    @classmethod
    def from_spec(cls, spec: Mapping[str, Mapping[str, object]], key: str = "parameters") -> ParameterSet:
        """Build from the model YAML's ``parameters:`` mapping.

        Parameters
        ----------
        spec : mapping
            ``name -> {value, bounds: [lo, hi], units, vary}``; ``bounds``, ``units``
            and ``vary`` are optional.
        key : str
            Config key prefix for error messages.
        """
        allowed = {"value", "bounds", "units", "vary"}
        out = []
        for name, entry in spec.items():
            where = f"{key}.{name}"
            if not isinstance(entry, Mapping):
                raise FitError(f"{where} must be a mapping with 'value' (and 'bounds', 'units')")
            for k in entry:
                if k not in allowed:
                    raise choice_error(where, k, allowed, "field")
            if "value" not in entry:
                raise FitError(f"{where}: 'value' is missing")
            lo, hi = _bounds_pair(f"{where}.bounds", entry.get("bounds", (-math.inf, math.inf)))
            vary = entry.get("vary", True)
            if not isinstance(vary, bool):
                raise FitError(f"{where}.vary={vary!r} must be true or false")
            out.append(
                Parameter(name, entry["value"], lo, hi, vary=vary, units=str(entry.get("units", "")), key=where)
            )
        return cls(out)

    def apply_config(
        self,
        fixed: Mapping[str, object] | None = None,
        bounds: Mapping[str, Sequence[object]] | None = None,
        key: str = "model",
    ) -> ParameterSet:
        """Apply the config's ``model.bounds`` then ``model.fixed``; return a new set.

        Parameters
        ----------
        fixed : mapping, optional
            ``name -> value``: the parameter takes this value and ``vary=False``. The
            value must lie within the (possibly new) bounds.
        bounds : mapping, optional
            ``name -> [lo, hi]``: new bounds; the current value must lie within them.
        key : str
            Config section for error messages (``model.fixed.k1``).

        Raises
        ------
        FitError
            Unknown parameter name (listing the valid ones), ``lo >= hi``, or a value
            outside its bounds. Nothing is repaired.
        """
        items = dict(self._items)
        for name, pair in (bounds or {}).items():
            where = f"{key}.bounds.{name}"
            if name not in items:
                raise choice_error(f"{key}.bounds", name, items, "parameter")
            lo, hi = _bounds_pair(where, pair, f"for a fixed value give {key}.fixed.{name}")
            items[name] = _replace(items[name], where, lo=lo, hi=hi)
        for name, value in (fixed or {}).items():
            where = f"{key}.fixed.{name}"
            if name not in items:
                raise choice_error(f"{key}.fixed", name, items, "parameter")
            items[name] = _replace(items[name], where, value=_as_float(where, value), vary=False)
        return ParameterSet(items.values())

    def with_values(self, x: Sequence[float] | np.ndarray) -> ParameterSet:
        """Return a copy with the varying parameters set to ``x`` (checked against bounds)."""
        x = np.asarray(x, dtype=float)
        names = self.names
        if x.shape != (len(names),):
            raise FitError(f"expected {len(names)} values for {names}, got shape {x.shape}")
        items = dict(self._items)
        for n, v in zip(names, x):
            items[n] = _replace(items[n], items[n].key or n, value=float(v))
        return ParameterSet(items.values())

    # -- views used by the optimisers --------------------------------------------
    @property
    def names(self) -> tuple[str, ...]:
        """Names of the varying parameters, in order."""
        return tuple(n for n, p in self._items.items() if p.vary)

    @property
    def x0(self) -> np.ndarray:
        """Values of the varying parameters, shape ``(n_par,)``."""
        return np.array([p.value for p in self._items.values() if p.vary], dtype=float)

    @property
    def lower(self) -> np.ndarray:
        """Lower bounds of the varying parameters."""
        return np.array([p.lo for p in self._items.values() if p.vary], dtype=float)

    @property
    def upper(self) -> np.ndarray:
        """Upper bounds of the varying parameters."""
        return np.array([p.hi for p in self._items.values() if p.vary], dtype=float)

    @property
    def units(self) -> tuple[str, ...]:
        """Units of the varying parameters."""
        return tuple(p.units for p in self._items.values() if p.vary)

    def full(self, x: Sequence[float] | np.ndarray | None = None) -> dict[str, float]:
        """All parameter values as ``{name: value}``, varying ones taken from ``x``."""
        values = {n: p.value for n, p in self._items.items()}
        if x is not None:
            x = np.asarray(x, dtype=float)
            names = self.names
            if x.shape != (len(names),):
                raise FitError(f"expected {len(names)} values for {names}, got shape {x.shape}")
            values.update(zip(names, (float(v) for v in x)))
        return values

    def full_matrix(self, X: np.ndarray) -> tuple[tuple[str, ...], np.ndarray]:
        """Expand a batch of varying values to all parameters.

        Parameters
        ----------
        X : ndarray, shape (n_sets, n_vary)

        Returns
        -------
        names : tuple of str
            All parameter names, in order.
        P : ndarray, shape (n_sets, n_all)
            Fixed parameters repeated in every row.
        """
        X = np.atleast_2d(np.asarray(X, dtype=float))
        names = tuple(self._items)
        vary = [p.vary for p in self._items.values()]
        if X.shape[1] != sum(vary):
            raise FitError(f"expected {sum(vary)} columns for {self.names}, got {X.shape[1]}")
        P = np.tile(np.array([p.value for p in self._items.values()]), (X.shape[0], 1))
        P[:, np.flatnonzero(vary)] = X
        return names, P

    # -- Mapping protocol -------------------------------------------------------------
    def __getitem__(self, name: str) -> Parameter:
        try:
            return self._items[name]
        except KeyError:
            raise choice_error("parameter", name, self._items, "parameter") from None

    def __iter__(self) -> Iterator[str]:
        return iter(self._items)

    def __len__(self) -> int:
        return len(self._items)

    def __repr__(self) -> str:
        body = ", ".join(
            f"{p.name}={p.value:g}[{p.lo:g},{p.hi:g}]{'' if p.vary else ' fixed'}" for p in self._items.values()
        )
        return f"ParameterSet({body})"


def _bounds_pair(where: str, pair: object, fixed: str = FIXED) -> tuple[float, float]:
    if isinstance(pair, (str, bytes)) or not isinstance(pair, Sequence) or len(pair) != 2:
        raise FitError(f"{where}={pair!r} must be a pair [lo, hi]")
    lo = -math.inf if pair[0] is None else _as_float(f"{where}[0]", pair[0])
    hi = math.inf if pair[1] is None else _as_float(f"{where}[1]", pair[1])
    if problem := bounds_problem(lo, hi, fixed):
        raise FitError(f"{where}: {problem}")
    return lo, hi


def _replace(p: Parameter, where: str, **changes: object) -> Parameter:
    """``dataclasses.replace`` with the config key used in any error message."""
    return replace(p, key=where, **changes)
