"""A loop's equations, composed from its blocks along python-control's connection maps.

:func:`loop_model` reads a genuine ``ct.InterconnectedSystem`` through its public
attributes (``syslist``, ``connect_map``, ``input_map``, ``output_map`` and the
signal labels) and composes its blocks' symbolic definitions
(:class:`~wingctl.blocks.base.BlockModel`) into one CasADi expression for the
loop's state derivative and outputs.  Blocks are substituted in signal order
(blocks whose outputs ignore their inputs first, then feedthrough blocks after
their sources); a cycle among feedthrough blocks is an algebraic loop and an
error.  Connections may be any weighted sums, as python-control allows.

Dropped samples: a loop input that feeds a ``may_drop`` block input is
*droppable*.  It gets a validity mask (1: sample present, 0: dropped), which
travels along the connections: a block output declared ``valid_if`` inherits
the masks of those inputs, and a droppable input's mask is the product of the
masks of its sources.  No NaN enters the expressions (see
:mod:`wingctl.blocks.base`).

The result (:class:`LoopModel`) serves every path: the compiled simulation
(:mod:`wingctl.sim.engine`), the exact linearisation (automatic
differentiation), the steady states (:mod:`wingctl.system.trim`) and the run
checks, which see every named signal of the loop.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field

import casadi as ca
import control as ct
import numpy as np

from ..blocks.base import Block, BlockModel

__all__ = ["LoopModel", "loop_model"]


@dataclass(eq=False)
class LoopModel:
    """The symbolic equations of a loop (see :func:`loop_model`).

    Attributes
    ----------
    system : control.InterconnectedSystem
        The loop.
    blocks : list of BlockModel
        The blocks' definitions, in ``syslist`` order.
    names : list of str
        The subsystems' names.
    x, u, m, p : casadi.SX
        Loop states, loop inputs, masks of the droppable loop inputs, parameters.
    dx, y : casadi.SX
        State derivative and loop outputs.
    y_valid : casadi.SX
        Validity (0/1) of each loop output (depends on ``m`` only).
    droppable : list of str
        The droppable loop inputs, in mask order.
    state_slices, param_slices : list of (int, int)
        Each block's slice of the loop's state and parameter vectors.
    p0 : ndarray
        The loop's parameter vector (the blocks' own values).
    signal_names : list of str
        Names of :attr:`signals`: ``"block.signal"`` for every block output and input.
    signals : casadi.SX
        Every block output, then every block input, in the order of ``signal_names``.
    unmasked_feeds : list of (str, casadi.SX)
        Block inputs that are not ``may_drop`` but are fed by a droppable signal:
        ``("block.input", validity)``; a run in which that validity is 0 is refused.
    """

    system: ct.InterconnectedSystem
    blocks: list[BlockModel]
    names: list[str]
    x: ca.SX
    u: ca.SX
    m: ca.SX
    p: ca.SX
    dx: ca.SX
    y: ca.SX
    y_valid: ca.SX
    droppable: list[str]
    state_slices: list[tuple[int, int]]
    param_slices: list[tuple[int, int]]
    p0: np.ndarray
    signal_names: list[str]
    signals: ca.SX
    unmasked_feeds: list[tuple[str, ca.SX]]
    _cache: dict = field(default_factory=dict, repr=False)

    # -- sizes and lookups ---------------------------------------------------------
    @property
    def nstates(self) -> int:
        return int(self.x.numel())

    @property
    def scales(self) -> np.ndarray:
        """Typical magnitude of every state (the blocks' declarations; read-only, built
        once: Newton and every integration ask for it)."""
        return self.derived("scales", _state_scales)

    def block(self, name: str) -> BlockModel:
        """A block's definition by subsystem name."""
        return self.blocks[self.names.index(name)]

    def index(self, name: str) -> int:
        """Position of a subsystem by name."""
        return self.names.index(name)

    def params_for(self, values: dict[str, np.ndarray]) -> np.ndarray:
        """The loop's parameter vector with some blocks' parameters replaced.

        Parameters
        ----------
        values : dict
            ``{subsystem name: parameter vector}``.
        """
        p = self.p0.copy()
        for name, v in values.items():
            a, b = self.param_slices[self.index(name)]
            v = np.asarray(v, dtype=float).ravel()
            if v.size != b - a:
                raise ValueError(f"block {name!r} has {b - a} parameters, got {v.size}")
            p[a:b] = v
        return p

    def derived(self, key: str, build):
        """A value derived from the loop alone, built by ``build(self)`` on first use and
        kept with the model (e.g. the run checks' map of the signals)."""
        if ("derived", key) not in self._cache:
            self._cache[("derived", key)] = build(self)
        return self._cache[("derived", key)]

    # -- numeric functions (built on first use) ------------------------------------
    def numeric(self, kind: str) -> NumericFunction:
        """:meth:`function` for fast repeated numeric calls (built once per loop model)."""
        key = ("numeric", kind)
        if key not in self._cache:
            self._cache[key] = NumericFunction(self.function(kind))
        return self._cache[key]

    def function(self, kind: str) -> ca.Function:
        """A CasADi function of ``(x, u, m, p)``.

        ``"f"``: dx; ``"g"``: (y, y_valid); ``"jac"``: (A, B, C, D), the exact
        Jacobians of dx and y with respect to x and u; ``"signals"``: every
        block output and input; ``"fjac"``: (dx, A); ``"fpjac"``: (A, dx/dp), dense.
        """
        if kind in self._cache:
            return self._cache[kind]
        args, names = [self.x, self.u, self.m, self.p], ["x", "u", "m", "p"]
        if kind == "f":
            fn = ca.Function("loop_f", args, [self.dx], names, ["dx"])
        elif kind == "g":
            fn = ca.Function("loop_g", args, [self.y, self.y_valid], names, ["y", "valid"])
        elif kind == "jac":
            outs = [
                ca.jacobian(self.dx, self.x),
                ca.jacobian(self.dx, self.u),
                ca.jacobian(self.y, self.x),
                ca.jacobian(self.y, self.u),
            ]
            fn = ca.Function("loop_jac", args, outs, names, ["A", "B", "C", "D"])
        elif kind == "fjac":
            A = ca.densify(ca.jacobian(self.dx, self.x))
            fn = ca.Function("loop_fjac", args, [self.dx, A], names, ["dx", "A"])
        elif kind == "fpjac":
            A = ca.densify(ca.jacobian(self.dx, self.x))
            Fp = ca.densify(ca.jacobian(self.dx, self.p))
            fn = ca.Function("loop_fpjac", args, [A, Fp], names, ["A", "Fp"])
        elif kind == "signals":
            fn = ca.Function("loop_signals", args, [self.signals], names, ["s"])
        else:
            raise ValueError(f"unknown function kind {kind!r}")
        self._cache[kind] = fn
        return fn


def _state_scales(lm: LoopModel) -> np.ndarray:
    a = np.concatenate([b.scales for b in lm.blocks if b.states] or [np.zeros(0)])
    a.flags.writeable = False
    return a


class NumericFunction:
    """Fast repeated evaluation of a CasADi function with dense outputs, through its buffer
    interface (about 1 us a call against 70 us for a plain call from Python); calls from
    several threads are serialised."""

    def __init__(self, fn: ca.Function) -> None:
        self._ins = [np.zeros(fn.nnz_in(i)) for i in range(fn.n_in())]
        self._outs = [np.zeros(fn.numel_out(i)) for i in range(fn.n_out())]
        self._shapes = [fn.size_out(i) for i in range(fn.n_out())]
        for i in range(fn.n_out()):
            if fn.nnz_out(i) != fn.numel_out(i):
                raise ValueError(f"output {i} of {fn.name()!r} is sparse: densify it")
        self._lock = threading.Lock()
        self._buf, self._eval = fn.buffer()
        for i, a in enumerate(self._ins):
            self._buf.set_arg(i, memoryview(a))
        for i, a in enumerate(self._outs):
            self._buf.set_res(i, memoryview(a))

    def __call__(self, *args) -> list[np.ndarray]:
        with self._lock:
            for a, v in zip(self._ins, args, strict=True):
                a[:] = np.ravel(v)
            self._eval()
            return [
                o.reshape(shape, order="F").copy()
                for o, shape in zip(self._outs, self._shapes, strict=True)
            ]


def _block_of(sys) -> BlockModel:
    if not isinstance(sys, Block):
        raise TypeError(
            f"subsystem {sys.name!r} is a {type(sys).__name__}, not a wingctl block: "
            "wingctl composes loops of blocks defined with wingctl.blocks.define"
        )
    return sys.model


def loop_model(system: ct.InterconnectedSystem) -> LoopModel:
    """Compose a loop of wingctl blocks into one symbolic model (see the module notes).

    Parameters
    ----------
    system : control.InterconnectedSystem
        A loop whose subsystems are all :class:`~wingctl.blocks.base.Block`.

    Returns
    -------
    LoopModel

    Raises
    ------
    TypeError
        A subsystem is not a wingctl block.
    ValueError
        An algebraic loop among feedthrough blocks.
    """
    if not isinstance(system, ct.InterconnectedSystem):
        raise TypeError(f"{system!r} is not a ct.InterconnectedSystem")
    subs = list(system.syslist)
    models = [_block_of(s) for s in subs]
    names = [s.name for s in subs]
    Cm = np.asarray(system.connect_map, dtype=float)
    Im = np.asarray(system.input_map, dtype=float)
    Om = np.asarray(system.output_map, dtype=float)
    in_off = np.cumsum([0] + [s.ninputs for s in subs]).tolist()
    out_off = np.cumsum([0] + [s.noutputs for s in subs]).tolist()
    st_off = np.cumsum([0] + [s.nstates for s in subs]).tolist()
    pr_off = np.cumsum([0] + [b.param_values.size for b in models]).tolist()
    n_u = system.ninputs
    # droppable loop inputs: those feeding a may_drop block input
    drop_rows = [
        in_off[b] + k for b, bm in enumerate(models) for k, s in enumerate(bm.inputs) if s.may_drop
    ]
    droppable = (
        [system.input_labels[q] for q in range(n_u) if np.any(Im[drop_rows, q] != 0)]
        if drop_rows
        else []
    )
    x = ca.SX.sym("x", system.nstates)
    u = ca.SX.sym("u", n_u)
    m = ca.SX.sym("m", len(droppable))
    p = ca.SX.sym("p", pr_off[-1])
    u_valid = [
        m[droppable.index(lab)] if lab in droppable else ca.SX(1) for lab in system.input_labels
    ]
    y_glob: list = [None] * out_off[-1]
    y_val: list = [ca.SX(1)] * out_off[-1]

    def block_inputs(b: int):
        """(values, validities) of block b's inputs from the current outputs; None if a
        source output is not known yet."""
        vals, valid = [], []
        for k in range(subs[b].ninputs):
            r = in_off[b] + k
            expr, val = ca.SX(0), ca.SX(1)
            for j in np.flatnonzero(Cm[r]):
                if y_glob[j] is None:
                    return None
                expr = expr + Cm[r, j] * y_glob[j]
                val = val * y_val[j]
            for q in np.flatnonzero(Im[r]):
                expr = expr + Im[r, q] * u[q]
                val = val * u_valid[q]
            vals.append(expr)
            valid.append(val)
        return vals, valid

    def symbols_of(b: int, vals, valid):
        bm = models[b]
        u_b = ca.vertcat(*vals) if vals else ca.SX(0, 1)
        idx = [bm.input_names.index(i) for i in bm.droppable]
        m_b = ca.vertcat(*[valid[i] for i in idx]) if idx else ca.SX(0, 1)
        return [x[st_off[b] : st_off[b + 1]], u_b, m_b, p[pr_off[b] : pr_off[b + 1]]]

    # 1. outputs, in signal order: blocks whose outputs ignore their inputs first
    order = [b for b, bm in enumerate(models) if not bm.feedthrough]
    for b in order:
        bm = models[b]
        zero_u = [ca.SX(0)] * len(bm.inputs)
        one_m = [ca.SX(1)] * len(bm.inputs)
        y_b = ca.substitute(
            bm.y, ca.vertcat(bm.x, bm.u, bm.m, bm.p), ca.vertcat(*symbols_of(b, zero_u, one_m))
        )
        for k in range(len(bm.outputs)):
            y_glob[out_off[b] + k] = y_b[k]
    pending = [b for b, bm in enumerate(models) if bm.feedthrough]
    while pending:
        ready = [(b, got) for b in pending if (got := block_inputs(b)) is not None]
        if not ready:
            raise ValueError(
                f"algebraic loop among feedthrough blocks {[names[b] for b in pending]} of "
                f"{system.name!r}"
            )
        b, (vals, valid) = ready[0]
        bm = models[b]
        y_b = ca.substitute(
            bm.y, ca.vertcat(bm.x, bm.u, bm.m, bm.p), ca.vertcat(*symbols_of(b, vals, valid))
        )
        for k in range(len(bm.outputs)):
            y_glob[out_off[b] + k] = y_b[k]
        order.append(b)
        pending.remove(b)
    # 2. validity masks along the connections (chains need one pass per block)
    for _ in range(len(subs)):
        for b in order:
            _, valid = block_inputs(b)
            bm = models[b]
            for k, o in enumerate(bm.output_names):
                v = ca.SX(1)
                for i in bm.valid_if.get(o, ()):
                    v = v * valid[bm.input_names.index(i)]
                y_val[out_off[b] + k] = v
    # 3. derivatives and block inputs with the final masks
    dx_parts, u_glob, u_val, unmasked = [], [], [], []
    for b in range(len(subs)):
        bm = models[b]
        vals, valid = block_inputs(b)
        if bm.states:
            dx_parts.append(
                ca.substitute(
                    bm.dx,
                    ca.vertcat(bm.x, bm.u, bm.m, bm.p),
                    ca.vertcat(*symbols_of(b, vals, valid)),
                )
            )
        u_glob += vals
        u_val += valid
        for k, sig in enumerate(bm.inputs):
            if not sig.may_drop and ca.symvar(valid[k]):
                unmasked.append((f"{names[b]}.{sig.name}", valid[k]))
    dx = ca.vertcat(*dx_parts) if dx_parts else ca.SX(0, 1)
    pool = y_glob + u_glob
    pool_val = y_val + u_val
    ys, yv = [], []
    for r in range(Om.shape[0]):
        e, v = ca.SX(0), ca.SX(1)
        for j in np.flatnonzero(Om[r]):
            e = e + Om[r, j] * pool[j]
            v = v * pool_val[j]
        ys.append(e)
        yv.append(v)
    sig_names = [f"{names[b]}.{o}" for b in range(len(subs)) for o in models[b].output_names]
    sig_names += [f"{names[b]}.{i}" for b in range(len(subs)) for i in models[b].input_names]
    return LoopModel(
        system=system,
        blocks=models,
        names=names,
        x=x,
        u=u,
        m=m,
        p=p,
        dx=dx,
        y=ca.vertcat(*ys) if ys else ca.SX(0, 1),
        y_valid=ca.vertcat(*yv) if yv else ca.SX(0, 1),
        droppable=droppable,
        state_slices=[(st_off[b], st_off[b + 1]) for b in range(len(subs))],
        param_slices=[(pr_off[b], pr_off[b + 1]) for b in range(len(subs))],
        p0=np.concatenate([bm.param_values for bm in models] or [np.zeros(0)]),
        signal_names=sig_names,
        signals=ca.vertcat(*(y_glob + u_glob)) if (y_glob + u_glob) else ca.SX(0, 1),
        unmasked_feeds=unmasked,
    )
