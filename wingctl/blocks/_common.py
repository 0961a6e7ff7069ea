"""Shared helpers of the block factories."""

from __future__ import annotations

from ..params import WingParams


class BlockParamsError(TypeError):
    """python-control ``params`` passed to a wingctl block (they are bound at build time)."""


def resolve(params: WingParams | None) -> WingParams:
    """The paper's parameters when None; otherwise check the type."""
    if params is None:
        return WingParams()
    if not isinstance(params, WingParams):
        raise TypeError(f"params must be a WingParams, got {type(params).__name__}")
    return params


def guard(name: str):
    """Raise if python-control hands a block a non-empty ``params`` dict.

    python-control's interconnect merges every block's ``params`` into one
    dict, so two blocks with a parameter of the same name would silently
    share one value.  wingctl blocks therefore bind their WingParams when
    they are built and accept no run-time parameters: change a parameter by
    building the block again from ``params.replace(...)``.
    """

    def check(p) -> None:
        if p:
            raise BlockParamsError(
                f"block {name!r} takes no python-control params (got {sorted(p)}); its "
                "parameters are bound at construction: build it from params.replace(...)"
            )

    return check
