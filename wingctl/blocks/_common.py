"""Shared machinery of the block factories.

Every wingctl block is a small *kernel* (plain floats in, lists of floats out,
no python-control) wrapped by :func:`make_block` into a ``ct.nlsys``.  The
kernel stays attached as ``block.kernel`` so a loop can evaluate its blocks
directly (see :mod:`wingctl.interconnect`) instead of through
python-control's generic signal sweep.
"""

from __future__ import annotations

from collections.abc import Sequence

import control as ct
import numpy as np

from ..errors import BlockParamsError
from ..params import WingParams


def resolve(params: WingParams | None) -> WingParams:
    """The paper's parameters when None; otherwise check the type."""
    if params is None:
        return WingParams()
    if not isinstance(params, WingParams):
        raise TypeError(f"params must be a WingParams, got {type(params).__name__}")
    return params


def reject_params(name: str, prm) -> None:
    """Raise if python-control hands a block a non-empty ``params`` dict.

    python-control's interconnect merges every block's ``params`` into one
    dict, so two blocks with a parameter of the same name would silently
    share one value.  wingctl blocks therefore bind their WingParams when
    they are built and accept no run-time parameters: change a parameter by
    building the block again from ``params.replace(...)``.
    """
    if prm:
        raise BlockParamsError(
            f"block {name!r} takes no python-control params (got {sorted(prm)}); its "
            "parameters are bound at construction: build it from params.replace(...)"
        )


class Kernel:
    """Interface of a block's mathematics.

    Attributes
    ----------
    nstates : int
        Number of states.
    feedthrough : bool
        Whether the outputs depend on the inputs (used to order the blocks of
        a loop).
    """

    nstates = 0
    feedthrough = True

    def f(self, x: Sequence[float], u: Sequence[float]) -> list[float]:
        """State derivative."""
        return []

    def g(self, x: Sequence[float], u: Sequence[float]) -> list[float]:  # pragma: no cover
        """Outputs."""
        raise NotImplementedError


def make_block(
    kernel: Kernel,
    *,
    inputs: list[str],
    outputs: list[str],
    states: list[str] | None = None,
    name: str,
) -> ct.NonlinearIOSystem:
    """Wrap a kernel into a named ``ct.nlsys`` (``block.kernel`` keeps the kernel)."""
    states = states or []
    if len(states) != kernel.nstates:
        raise ValueError(f"{name}: {len(states)} state names for {kernel.nstates} states")

    def outfcn(t, x, u, prm):
        reject_params(name, prm)
        return np.array(kernel.g(x.tolist(), u.tolist()), dtype=float)

    if kernel.nstates:

        def updfcn(t, x, u, prm):
            reject_params(name, prm)
            return np.array(kernel.f(x.tolist(), u.tolist()), dtype=float)
    else:
        updfcn = None

    kw = dict(inputs=inputs or 0, outputs=outputs, name=name)
    if states:
        kw["states"] = states
    sys = ct.nlsys(updfcn, outfcn, **kw)
    sys.kernel = kernel
    return sys
