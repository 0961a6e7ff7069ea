"""The block protocol: one symbolic definition per box of the diagram.

A block is written once, as CasADi expressions (``casadi.SX``) for its state
derivative and its outputs, in terms of named states, inputs and numeric
parameters.  Everything else is derived from that one definition:

- the python-control system (:class:`Block`, a ``ct.NonlinearIOSystem`` whose
  update and output functions evaluate the compiled expressions);
- exact Jacobians and higher derivatives, by automatic differentiation;
- the compiled right-hand side of any loop the block is part of
  (:mod:`wingctl.system.compose`);
- C code (:mod:`wingctl.export`).

A :class:`BlockModel` also declares the block's part of a steady state
(``rest``: its state at rest given its inputs), the typical magnitudes of its
states (for tolerances), and its own run checks (e.g. the EKF's covariance
stays positive definite), so generic code never names a block's signals.

Dropped samples.  An input declared with ``may_drop=True`` (a sensor value)
may be NaN, meaning "no sample".  No NaN ever enters the expressions: the
symbolic model receives the value (NaN replaced by 0) and a validity mask
``valid[input]`` (1 or 0), and an output declared in ``valid_if`` is reported
NaN where a mask it depends on is 0.  The python-control wrapper and the
compiled path both apply this rule at their boundary.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import casadi as ca
import control as ct
import numpy as np

from ..errors import BlockParamsError
from ..params import WingParams
from .evaluator import Evaluator
from .signals import Finding, Names, Signal, Symbols, flatten_params

__all__ = [
    "Block",
    "BlockModel",
    "Finding",
    "Signal",
    "define",
    "resolve",
]


@dataclass(frozen=True, eq=False)
class BlockModel:
    """The one definition of a block (see the module notes); built by :func:`define`.

    Attributes
    ----------
    name : str
        Default system name.
    inputs, outputs, states : tuple of Signal
        Signals in order.
    param_slices : tuple of (str, int, int)
        Name and slice of each parameter in the parameter vector.
    param_values : ndarray
        The parameter values the block was built with.
    x, u, m, p : casadi.SX
        The symbols: states, inputs, masks (one per ``may_drop`` input), parameters.
    dx, y : casadi.SX
        The state derivative and the outputs.
    valid_if : dict
        ``{output: (may_drop inputs it needs)}``.
    rest : callable or None
        ``rest(inputs, outputs) -> state``: the block's state at rest for constant
        inputs (a dict by input name), given hints about its outputs (a dict, possibly
        empty); None: solve ``dx = 0`` for the state by Newton.
    checks : tuple of callable
        ``check(view) -> list[Finding]``, run after every simulation
        (``view`` is a :class:`wingctl.sim.checks.BlockView`).
    initial : callable or None
        ``initial() -> state``: the default initial state (zeros if None).
    config : WingParams or None
        The wing parameters the block was built from.
    values_from : callable or None
        ``values_from(params) -> ndarray``: the parameter vector of the same block for
        another wing (lets a compiled loop change a block's parameters, e.g. in a Monte
        Carlo study, without rebuilding).
    info : dict
        Block-specific extras (e.g. the EKF's Q and R).
    """

    name: str
    inputs: tuple[Signal, ...]
    outputs: tuple[Signal, ...]
    states: tuple[Signal, ...]
    param_slices: tuple[tuple[str, int, int], ...]
    param_values: np.ndarray
    x: ca.SX
    u: ca.SX
    m: ca.SX
    p: ca.SX
    dx: ca.SX
    y: ca.SX
    valid_if: dict[str, tuple[str, ...]]
    rest: Callable | None = None
    checks: tuple[Callable, ...] = ()
    initial: Callable | None = None
    config: WingParams | None = None
    values_from: Callable | None = None
    info: dict = field(default_factory=dict)

    # -- derived ---------------------------------------------------------------------
    @property
    def input_names(self) -> list[str]:
        return [s.name for s in self.inputs]

    @property
    def output_names(self) -> list[str]:
        return [s.name for s in self.outputs]

    @property
    def state_names(self) -> list[str]:
        return [s.name for s in self.states]

    @property
    def droppable(self) -> list[str]:
        """Names of the ``may_drop`` inputs, in mask order."""
        return [s.name for s in self.inputs if s.may_drop]

    @property
    def scales(self) -> np.ndarray:
        """Typical magnitude of each state (its unit)."""
        return np.array([s.scale for s in self.states], dtype=float)

    @property
    def feedthrough(self) -> bool:
        """Whether any output depends on an input (orders the blocks of a loop)."""
        return bool(self.u.numel()) and ca.depends_on(self.y, self.u)

    def functions(self) -> ca.Function:
        """``fg(x, u, m, p) -> (dx, y)`` as one CasADi function (built once)."""
        return self._fg

    @cached_property
    def _fg(self) -> ca.Function:
        return ca.Function(
            self.name,
            [self.x, self.u, self.m, self.p],
            [self.dx, self.y],
            ["x", "u", "m", "p"],
            ["dx", "y"],
        )

    def values_for(self, params: WingParams) -> np.ndarray:
        """The parameter vector of this block for another wing (``values_from``)."""
        if self.values_from is None:
            raise ValueError(f"block {self.name!r} cannot change its parameters")
        v = self.values_from(params)
        if isinstance(v, Mapping):
            v = flatten_params(v)[1]
        v = np.asarray(v, dtype=float).ravel()
        if v.shape != self.param_values.shape:
            raise ValueError(
                f"block {self.name!r}: {v.size} parameters for {self.param_values.size}"
            )
        return v

    def param(self, name: str) -> np.ndarray:
        """The value of one named parameter (an array; scalars have one entry)."""
        for n, a, b in self.param_slices:
            if n == name:
                return self.param_values[a:b]
        raise KeyError(f"block {self.name!r} has no parameter {name!r}")

    def output_valid(self, masks: Mapping[str, np.ndarray | float]) -> dict[str, Any]:
        """Validity (0/1) of each output given the masks of the droppable inputs."""
        out = {}
        for o in self.output_names:
            v: Any = 1.0
            for i in self.valid_if.get(o, ()):
                v = v * masks[i]
            out[o] = v
        return out


def define(
    name: str,
    *,
    inputs: Sequence[Signal],
    outputs: Sequence[Signal],
    states: Sequence[Signal] = (),
    params: Mapping[str, Any] | None = None,
    equations: Callable[[Symbols], tuple[Mapping[str, Any], Mapping[str, Any]]],
    valid_if: Mapping[str, Sequence[str]] | None = None,
    rest: Callable | None = None,
    checks: Sequence[Callable] = (),
    initial: Callable | None = None,
    config: WingParams | None = None,
    values_from: Callable | None = None,
    info: Mapping[str, Any] | None = None,
) -> BlockModel:
    """Build a :class:`BlockModel` from symbolic equations.

    Parameters
    ----------
    name : str
        Default system name.
    inputs, outputs, states : sequence of Signal
        The block's signals (states may be empty: a static block).
    params : mapping, optional
        Named numeric parameters (floats or 1-D arrays); they become CasADi
        symbols, so a compiled loop can change them without rebuilding.
    equations : callable
        ``equations(v) -> (dx, y)`` with ``v`` a :class:`Symbols` (``v.x.theta``,
        ``v.u.P``, ``v.valid.theta_meas``, ``v.p.k``) and ``dx``, ``y`` mappings from
        state and output names to expressions.
    valid_if : mapping, optional
        ``{output: [may_drop inputs]}``: the output is missing (NaN) where any of
        those inputs is.
    rest, checks, initial, config, values_from, info
        See :class:`BlockModel`.

    Returns
    -------
    BlockModel

    Examples
    --------
    >>> from wingctl.blocks.base import Signal, define
    >>> lag = define(
    ...     "lag",
    ...     inputs=[Signal("u", "1")],
    ...     outputs=[Signal("y", "1")],
    ...     states=[Signal("y", "1")],
    ...     params={"tau": 2.0},
    ...     equations=lambda v: ({"y": (v.u.u - v.x.y) / v.p.tau}, {"y": v.x.y}),
    ... )
    >>> float(lag.functions()([1.0], [3.0], [], lag.param_values)[0])
    1.0
    """
    inputs, outputs, states = tuple(inputs), tuple(outputs), tuple(states)
    for kind, sigs in (("input", inputs), ("output", outputs), ("state", states)):
        names = [s.name for s in sigs]
        if len(set(names)) != len(names):
            raise ValueError(f"block {name!r}: duplicate {kind} names {names}")
        for s in sigs:
            if not (math.isfinite(s.scale) and s.scale > 0):
                raise ValueError(f"block {name!r}: {kind} {s.name!r} scale must be > 0")
    slices, values = flatten_params(params or {})
    x = ca.SX.sym("x", len(states))
    u = ca.SX.sym("u", len(inputs))
    drop = [s.name for s in inputs if s.may_drop]
    m = ca.SX.sym("m", len(drop))
    p = ca.SX.sym("p", values.size)
    ptab = {n: (p[a] if b - a == 1 else p[a:b]) for n, a, b in slices}
    v = Symbols(
        x=Names({s.name: x[i] for i, s in enumerate(states)}),
        u=Names({s.name: u[i] for i, s in enumerate(inputs)}),
        valid=Names({n: m[i] for i, n in enumerate(drop)}),
        p=Names(ptab),
    )
    dx_map, y_map = equations(v)
    missing = [s.name for s in states if s.name not in dx_map] + [
        s.name for s in outputs if s.name not in y_map
    ]
    extra = sorted(set(dx_map) - {s.name for s in states}) + sorted(
        set(y_map) - {s.name for s in outputs}
    )
    if missing or extra:
        raise ValueError(f"block {name!r}: equations missing {missing}, unknown {extra}")
    dx = ca.vertcat(*[ca.SX(dx_map[s.name]) for s in states]) if states else ca.SX(0, 1)
    y = ca.vertcat(*[ca.SX(y_map[s.name]) for s in outputs]) if outputs else ca.SX(0, 1)
    vi = {o: tuple(i) for o, i in (valid_if or {}).items()}
    for o, ins in vi.items():
        if o not in [s.name for s in outputs] or any(i not in drop for i in ins):
            raise ValueError(f"block {name!r}: valid_if {o!r}: {ins} must be may_drop inputs")
    return BlockModel(
        name=name,
        inputs=inputs,
        outputs=outputs,
        states=states,
        param_slices=tuple(slices),
        param_values=values,
        x=x,
        u=u,
        m=m,
        p=p,
        dx=dx,
        y=y,
        valid_if=vi,
        rest=rest,
        checks=tuple(checks),
        initial=initial,
        config=config,
        values_from=values_from,
        info=dict(info or {}),
    )


def resolve(params: WingParams | None) -> WingParams:
    """The paper's parameters when None; otherwise check the type and the physics.

    Raises
    ------
    TypeError
        ``params`` is not a :class:`WingParams`.
    ParameterError
        The wing is not physically consistent (see :func:`wingctl.model.check_wing`).
    """
    from ..model.consistency import check_wing

    if params is None:
        params = WingParams()
    if not isinstance(params, WingParams):
        raise TypeError(f"params must be a WingParams, got {type(params).__name__}")
    check_wing(params)
    return params


def _reject_params(name: str, prm) -> None:
    """python-control merges every block's ``params`` dict in a loop, so two blocks with a
    parameter of the same name would share one value: wingctl blocks bind theirs."""
    if prm:
        raise BlockParamsError(
            f"block {name!r} takes no python-control params (got {sorted(prm)}); its "
            "parameters are bound at construction: build it from params.replace(...)"
        )


class Block(ct.NonlinearIOSystem):
    """A python-control system evaluating a :class:`BlockModel`.

    It is a genuine ``ct.NonlinearIOSystem`` (constructed through its public
    constructor), so it works with ``ct.interconnect``, ``ct.input_output_response``,
    ``ct.linearize`` and the rest of python-control.  ``model`` is the symbolic
    definition.  NaN in a ``may_drop`` input is a dropped sample (module notes).

    Parameters
    ----------
    model : BlockModel
        The definition.
    name : str, optional
        System name (default ``model.name``).
    """

    def __init__(self, model: BlockModel, name: str | None = None) -> None:
        self.model = model
        ev = Evaluator(model)
        drop_idx = [i for i, s in enumerate(model.inputs) if s.may_drop]
        out_masks = [
            [model.droppable.index(i) for i in model.valid_if.get(o, ())]
            for o in model.output_names
        ]
        sysname = name or model.name

        def prepare(x, u):
            ev.x[:] = x
            ev.u[:] = np.asarray(u, dtype=float).reshape(-1)
            for k, i in enumerate(drop_idx):
                ok = ev.u[i] == ev.u[i]
                ev.m[k] = 1.0 if ok else 0.0
                if not ok:
                    ev.u[i] = 0.0
            ev()

        def outfcn(t, x, u, prm):
            _reject_params(sysname, prm)
            with ev.lock:
                prepare(x, u)
                y = ev.y.copy()
                m = ev.m.copy()
            for j, mk in enumerate(out_masks):
                if any(m[k] == 0.0 for k in mk):
                    y[j] = math.nan
            return y

        def updfcn(t, x, u, prm):
            _reject_params(sysname, prm)
            with ev.lock:
                prepare(x, u)
                return ev.dx.copy()

        kw: dict[str, Any] = dict(
            inputs=model.input_names or 0, outputs=model.output_names, name=sysname
        )
        if model.states:
            kw["states"] = model.state_names
        super().__init__(updfcn if model.states else None, outfcn, **kw)

    def default_state(self) -> np.ndarray:
        """The block's default initial state (zeros unless the model says otherwise)."""
        if self.model.initial is not None:
            return np.asarray(self.model.initial(), dtype=float)
        return np.zeros(self.nstates)
