"""The named parts a block is made of: signals and states, run-check findings, and the
symbol tables its equations receive (:mod:`wingctl.blocks.base` builds blocks from them)."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

__all__ = ["Finding", "LazyMapping", "Names", "Signal", "Symbols", "flatten_params"]


@dataclass(frozen=True)
class Signal:
    """A named signal or state of a block.

    Attributes
    ----------
    name : str
        The name, as in the paper's diagram (``theta``, ``alpha_hat``, ``P_cmd``).
    unit : str
        SI unit.
    doc : str
        One line of meaning.
    scale : float
        Typical magnitude, in ``unit`` (sets absolute tolerances: ``atol = rtol * scale``).
    may_drop : bool
        For inputs: NaN is allowed and means a dropped sample (see the module notes).
    bounds : (float, float) or None
        For inputs: the valid range, in ``unit``; a loop input outside it is refused
        before a simulation starts (:func:`wingctl.sim.checks.check_inputs`).
    bounds_text : str
        How that error names the range (default ``the valid range [lo, hi] unit``).
    bounds_note : str
        Appended to that error (why the range, or what the value probably meant).
    """

    name: str
    unit: str
    doc: str = ""
    scale: float = 1.0
    may_drop: bool = False
    bounds: tuple[float, float] | None = None
    bounds_text: str = ""
    bounds_note: str = ""


@dataclass(frozen=True)
class Finding:
    """What a block's run check found: a warning or an error about one run.

    Attributes
    ----------
    kind : {"warning", "error"}
        An error makes :func:`wingctl.simulate` raise, a warning is issued.
    category : type
        The warning or exception class to raise.
    message : str
        One line, naming the quantity and the time.
    data : Mapping
        Details kept on the response (e.g. ``{"saturation": SaturationReport}``); a
        :class:`LazyMapping` computes a detail when it is first read.
    """

    kind: str
    category: type
    message: str
    data: Mapping = field(default_factory=dict)


class LazyMapping(Mapping):
    """A read-only mapping whose values are computed on first access, once each.

    Parameters
    ----------
    keys : iterable of str
        The keys (``in`` and iteration know them without computing anything).
    fetch : callable
        ``fetch(key)`` computes a key's value (picklable if the mapping must be).
    """

    def __init__(self, keys, fetch) -> None:
        self._keys, self._fetch, self._got = list(keys), fetch, {}
        self._set = frozenset(self._keys)

    def __getitem__(self, key):
        if key not in self._set:
            raise KeyError(key)
        if key not in self._got:
            self._got[key] = self._fetch(key)
        return self._got[key]

    def __contains__(self, key) -> bool:
        return key in self._set

    def __iter__(self):
        return iter(self._keys)

    def __len__(self) -> int:
        return len(self._keys)


class Names:
    """Attribute and item access to named symbols (``v.x.theta`` or ``v.x["theta"]``)."""

    def __init__(self, table: Mapping[str, Any]) -> None:
        object.__setattr__(self, "_t", dict(table))

    def __getattr__(self, name: str):
        try:
            return self._t[name]
        except KeyError:
            raise AttributeError(f"no symbol {name!r}; known: {sorted(self._t)}") from None

    def __getitem__(self, name: str):
        return self._t[name]

    def __contains__(self, name: str) -> bool:
        return name in self._t


@dataclass(frozen=True)
class Symbols:
    """The symbols handed to a block's equations: states ``x``, inputs ``u``,
    masks ``valid`` (of the ``may_drop`` inputs) and parameters ``p``."""

    x: Names
    u: Names
    valid: Names
    p: Names


def flatten_params(params: Mapping[str, Any]) -> tuple[list[tuple[str, int, int]], np.ndarray]:
    """Named parameters (scalars or 1-D arrays) as slices of one float vector."""
    slices, values, k = [], [], 0
    for name, v in params.items():
        a = np.atleast_1d(np.asarray(v, dtype=float)).ravel()
        if not np.all(np.isfinite(a)):
            raise ValueError(f"parameter {name!r} = {v!r} is not finite")
        slices.append((name, k, k + a.size))
        values.append(a)
        k += a.size
    return slices, (np.concatenate(values) if values else np.zeros(0))
