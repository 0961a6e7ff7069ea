"""Free and fixed parameters by name, with bounds from the WingParams field metadata.

A stage declares which parameters it can fit (:class:`ParameterSpec` s, mostly
:class:`~wingctl.params.WingParams` fields, plus "virtual" ones such as
``I_t_scale``, a factor on the whole I_t(P) polynomial) and its default free
set.  :func:`select_free` turns the user's ``free`` and ``fix`` lists into the
free set, rejecting an unknown name with the list of valid ones.
:func:`fit_bounds` gives the closed bounds the optimiser needs, strictly inside
an open range such as E_t in (0, inf).
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

from ..errors import ParameterError
from ..params import WingParams
from ..params.wing import field_range

__all__ = ["ParameterSpec", "field_spec", "fit_bounds", "parse_names", "select_free"]


@dataclass(frozen=True)
class ParameterSpec:
    """A parameter a calibration stage can fit.

    Attributes
    ----------
    name, unit, doc : str
        Name (a WingParams field, or a virtual parameter), SI unit, meaning.
    lo, hi : float
        Valid range.
    lo_open, hi_open : bool
        Whether the range excludes its ends.
    kind : str
        ``"real"`` (continuous, fitted) or ``"int"`` (a discrete choice,
        compared by residual).
    """

    name: str
    unit: str
    lo: float
    hi: float
    lo_open: bool = False
    hi_open: bool = False
    doc: str = ""
    kind: str = "real"


def field_spec(name: str) -> ParameterSpec:
    """The :class:`ParameterSpec` of a WingParams field, from its metadata.

    Examples
    --------
    >>> s = field_spec("theta_nat")
    >>> s.unit, s.lo, round(s.hi, 4), s.lo_open
    ('rad', 0, 1.5708, True)
    """
    rng = field_range(name)  # ParameterError for a name that is not a field
    m = {f.name: f for f in dataclasses.fields(WingParams)}[name].metadata
    return ParameterSpec(
        name=name, doc=m["doc"], kind="int" if m["kind"] == "int" else "real", **rng
    )


def fit_bounds(spec: ParameterSpec) -> tuple[float, float]:
    """Closed bounds for the optimiser, inside the valid range of ``spec``.

    An open end at 0 becomes 1e-300 (the scaled optimiser then cannot reach 0);
    any other open end is moved inwards by one part in 1e12.
    """

    def inwards(v: float, up: bool) -> float:
        if not math.isfinite(v):
            return v
        if v == 0.0:
            return 1e-300 if up else -1e-300
        return v + (1e-12 if up else -1e-12) * abs(v)

    lo = inwards(spec.lo, True) if spec.lo_open else spec.lo
    hi = inwards(spec.hi, False) if spec.hi_open else spec.hi
    return lo, hi


def parse_names(text: str | Iterable[str] | None) -> tuple[str, ...]:
    """``"E_t, theta_nat"`` or ``["E_t", "theta_nat"]`` as a tuple of names (no empties)."""
    if text is None:
        return ()
    items = text.split(",") if isinstance(text, str) else list(text)
    return tuple(n.strip() for n in items if n.strip())


def _check_names(
    names: Sequence[str], option: str, valid: Mapping[str, ParameterSpec], stage: str
) -> None:
    field_names = {f.name for f in dataclasses.fields(WingParams)}
    listing = ", ".join(valid)
    for n in names:
        if n in valid:
            continue
        if n in field_names:
            raise ParameterError(
                f"{option}: {n!r} does not enter the {stage} stage; parameters it can "
                f"fit: {listing}"
            )
        close = difflib.get_close_matches(n, list(valid), n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise ParameterError(
            f"{option}: unknown parameter {n!r}{hint}; the {stage} stage can fit: {listing}"
        )
    twice = sorted({n for n in names if list(names).count(n) > 1})
    if twice:
        raise ParameterError(f"{option}: {', '.join(twice)} given more than once")


def select_free(
    free: str | Iterable[str] | None,
    fix: str | Iterable[str] | None,
    valid: Mapping[str, ParameterSpec],
    default: Sequence[str],
    stage: str,
) -> tuple[str, ...]:
    """The free parameters of a stage from the user's ``free`` and ``fix`` lists.

    Parameters
    ----------
    free : str, iterable of str or None
        Names to fit (comma-separated text or a list); None or empty means
        the stage's ``default``.
    fix : str, iterable of str or None
        Names held at the configuration's values (removed from the free set).
    valid : mapping of str to ParameterSpec
        What the stage can fit, in display order.
    default : sequence of str
        The default free set.
    stage : str
        Stage name for messages.

    Returns
    -------
    tuple of str
        The free names, in the order of ``valid``.

    Raises
    ------
    ParameterError
        An unknown name (listing the valid ones), a name given twice or in both
        lists, or nothing left free.

    Examples
    --------
    >>> from wingctl.calibrate.parameters import field_spec
    >>> valid = {n: field_spec(n) for n in ("E_t", "theta_nat")}
    >>> select_free("E_t,theta_nat", "theta_nat", valid, ["E_t"], "static")
    Traceback (most recent call last):
    ...
    wingctl.errors.ParameterError: theta_nat is both free (--free) and fixed (--fix)
    >>> select_free(None, None, valid, ["E_t"], "static")
    ('E_t',)
    """
    free_names, fix_names = parse_names(free), parse_names(fix)
    _check_names(free_names, "--free", valid, stage)
    _check_names(fix_names, "--fix", valid, stage)
    both = [n for n in free_names if n in fix_names]
    if both:
        raise ParameterError(f"{', '.join(both)} is both free (--free) and fixed (--fix)")
    chosen = set(free_names or default) - set(fix_names)
    if not chosen:
        raise ParameterError(
            f"no free parameter left for the {stage} stage (fixed: {', '.join(fix_names)}); "
            f"it can fit: {', '.join(valid)}"
        )
    return tuple(n for n in valid if n in chosen)
