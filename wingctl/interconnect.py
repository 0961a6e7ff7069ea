"""``ct.interconnect`` with a direct evaluation of wingctl blocks.

python-control evaluates an interconnected system by sweeping every block's
output function until the internal signals stop changing.  For the paper's
six-block loop that is four sweeps per right-hand-side call, each through
python-control's generic per-block wrappers.  That costs about 280 us per call,
ten times the arithmetic.

:func:`interconnect` builds the system with ``ct.interconnect`` exactly as
given, so the result keeps python-control's signals, subsystems and
connection table and works with ``input_output_response``, ``linearize``,
``find_operating_point`` and the rest.  It then reads python-control's own
connection maps once and orders the blocks so that each is evaluated exactly
once per call, calling the blocks' kernels (:mod:`wingctl.blocks._common`)
directly.  If a block has no kernel, a connection sums several signals
through non-unit gains, or the feedthrough graph has a cycle (an algebraic
loop), the system falls back to python-control's sweep unchanged.

A flat system also offers its exact Jacobian, :meth:`FlatInterconnect.jacobian`,
assembled from the kernels' own ``jacobian`` methods through the connection
maps, and ``linearize`` (which ``control.linearize`` calls) uses it instead of
finite differences.  Its right-hand side and outputs are generated once as
straight-line Python calling the kernels (:meth:`FlatInterconnect._straight_line`);
:mod:`wingctl.fast` compiles the same loop with numba.
"""

from __future__ import annotations

import control as ct
import numpy as np

from .blocks._common import reject_params

__all__ = ["FlatInterconnect", "interconnect"]


def _sources(row_out: np.ndarray, row_in: np.ndarray):
    """Single source of one signal: ('y', index) | ('u', index) | ('0', 0); None if a sum."""
    nz_out = np.flatnonzero(row_out)
    nz_in = np.flatnonzero(row_in)
    if len(nz_out) + len(nz_in) == 0:
        return ("0", 0)
    if len(nz_out) + len(nz_in) > 1:
        return None
    if len(nz_out) == 1:
        return ("y", int(nz_out[0])) if row_out[nz_out[0]] == 1 else None
    return ("u", int(nz_in[0])) if row_in[nz_in[0]] == 1 else None


class FlatInterconnect(ct.InterconnectedSystem):
    """An ``InterconnectedSystem`` whose blocks are evaluated once each, in order.

    Created by :func:`interconnect`; ``flat`` is False when the system had to
    fall back to python-control's generic evaluation (``flat_reason`` says
    why).
    """

    flat = False
    flat_reason = "not compiled"

    # -- compilation -------------------------------------------------------------------
    def _compile(self) -> None:
        kernels = [getattr(s, "kernel", None) for s in self.syslist]
        if any(k is None for k in kernels):
            missing = [s.name for s, k in zip(self.syslist, kernels, strict=True) if k is None]
            self.flat_reason = f"blocks without a kernel: {missing}"
            return
        n_out = self.connect_map.shape[1]
        in_off, out_off, st_off = [], [], []
        i = o = s = 0
        for sub in self.syslist:
            in_off.append(i)
            out_off.append(o)
            st_off.append(s)
            i += sub.ninputs
            o += sub.noutputs
            s += sub.nstates
        # where each block input comes from
        feeds = []
        for b, sub in enumerate(self.syslist):
            src = []
            for k in range(sub.ninputs):
                r = in_off[b] + k
                one = _sources(self.connect_map[r], self.input_map[r])
                if one is None:
                    self.flat_reason = f"input {k} of {sub.name!r} is a weighted sum"
                    return
                src.append(one)
            feeds.append(src)
        # where each system output comes from (outputs, then block inputs)
        outs = []
        for r in range(self.output_map.shape[0]):
            row = self.output_map[r]
            nz = np.flatnonzero(row)
            if len(nz) != 1 or row[nz[0]] != 1:
                self.flat_reason = f"system output {r} is a weighted sum"
                return
            outs.append(int(nz[0]))
        # evaluation order: blocks whose outputs ignore their inputs first, then the
        # feedthrough blocks in topological order of their output-to-input edges
        owner = np.repeat(
            np.arange(len(self.syslist)), [sub.noutputs for sub in self.syslist]
        ).tolist()
        direct = [b for b, k in enumerate(kernels) if not k.feedthrough]
        pending = [b for b, k in enumerate(kernels) if k.feedthrough]
        order = list(direct)
        done = set(direct)
        while pending:
            ready = [
                b
                for b in pending
                if all(kind != "y" or owner[idx] in done for kind, idx in feeds[b])
            ]
            if not ready:
                self.flat_reason = "algebraic loop among feedthrough blocks " + str(
                    [self.syslist[b].name for b in pending]
                )
                return
            for b in ready:
                order.append(b)
                done.add(b)
                pending.remove(b)
        self._k = kernels
        self._feeds = feeds
        self._order = order
        self._yslice = [
            (out_off[b], out_off[b] + sub.noutputs) for b, sub in enumerate(self.syslist)
        ]
        self._xslice = [(st_off[b], st_off[b] + sub.nstates) for b, sub in enumerate(self.syslist)]
        self._stateful = [b for b, sub in enumerate(self.syslist) if sub.nstates]
        self._outs = outs
        self._n_out = n_out
        self._in_off = in_off
        self._rhs_list, self._out_list = self._straight_line(owner, out_off)
        self.flat = True
        self.flat_reason = ""

    def _straight_line(self, owner, out_off):
        """The loop's f and g as generated straight-line Python (no per-call loops).

        The same calls, in the same order and with the same arguments, as
        :meth:`_signals`; only the bookkeeping is unrolled once here.
        """
        ns = {}
        lines = []

        def src(kind, i):
            if kind == "u":
                return f"u[{i}]"
            if kind == "y":
                return f"y{owner[i]}[{i - out_off[owner[i]]}]"
            return "0.0"

        ins = {
            b: "[" + ", ".join(src(kind, i) for kind, i in self._feeds[b]) + "]"
            for b in range(len(self._k))
        }
        for b in self._order:
            k = self._k[b]
            ns[f"g{b}"] = k.g
            x0, x1 = self._xslice[b]
            if k.feedthrough:
                lines.append(f"    u{b} = {ins[b]}")
                lines.append(f"    y{b} = g{b}(x[{x0}:{x1}], u{b})")
            else:
                lines.append(f"    y{b} = g{b}(x[{x0}:{x1}], None)")
        body = list(lines)
        for b in range(len(self._k)):
            if not self._k[b].feedthrough:
                body.append(f"    u{b} = {ins[b]}")
        derivs = []
        for b in self._stateful:
            ns[f"f{b}"] = self._k[b].f
            x0, x1 = self._xslice[b]
            derivs.append(f"*f{b}(x[{x0}:{x1}], u{b})")
        flat_u = [f"u{b}[{r}]" for b in range(len(self._k)) for r in range(len(self._feeds[b]))]
        outs = []
        for i in self._outs:
            outs.append(src("y", i) if i < self._n_out else flat_u[i - self._n_out])
        code = "def _rhs_list(x, u):\n" + "\n".join(body) + f"\n    return [{', '.join(derivs)}]\n"
        code += "def _out_list(x, u):\n" + "\n".join(body) + f"\n    return [{', '.join(outs)}]\n"
        exec(compile(code, f"<wingctl loop {self.name}>", "exec"), ns)
        return ns["_rhs_list"], ns["_out_list"]

    # -- evaluation ----------------------------------------------------------------------
    def _signals(self, x: list[float], u: list[float]):
        """All block outputs (flat list) and every block's input list."""
        y = [0.0] * self._n_out
        ub: list[list[float] | None] = [None] * len(self._k)
        for b in self._order:
            k = self._k[b]
            if k.feedthrough:
                ub[b] = [
                    y[i] if kind == "y" else (u[i] if kind == "u" else 0.0)
                    for kind, i in self._feeds[b]
                ]
            x0, x1 = self._xslice[b]
            y0, y1 = self._yslice[b]
            y[y0:y1] = k.g(x[x0:x1], ub[b])
        for b in range(len(self._k)):
            if ub[b] is None:
                ub[b] = [
                    y[i] if kind == "y" else (u[i] if kind == "u" else 0.0)
                    for kind, i in self._feeds[b]
                ]
        return y, ub

    def _rhs(self, t, x, u):
        if not self.flat:
            return super()._rhs(t, x, u)
        xl = np.asarray(x, dtype=float).tolist()
        _y, ub = self._signals(xl, np.asarray(u, dtype=float).ravel().tolist())
        dx: list[float] = []
        for b in self._stateful:
            x0, x1 = self._xslice[b]
            dx += self._k[b].f(xl[x0:x1], ub[b])
        return np.array(dx)

    def _out(self, t, x, u):
        if not self.flat:
            return super()._out(t, x, u)
        y, ub = self._signals(
            np.asarray(x, dtype=float).tolist(), np.asarray(u, dtype=float).ravel().tolist()
        )
        n = self._n_out
        flat_u = [v for b in range(len(ub)) for v in ub[b]]
        return np.array([y[i] if i < n else flat_u[i - n] for i in self._outs])

    # -- exact Jacobian ------------------------------------------------------------------
    @property
    def has_jacobian(self) -> bool:
        """Whether :meth:`jacobian` is available (flat, and every kernel has one)."""
        if not self.flat:
            return False
        return all(
            hasattr(k, "jacobian") or (k.nstates == 0 and sub.ninputs == 0)
            for k, sub in zip(self._k, self.syslist, strict=True)
        )

    def jacobian(self, x, u) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Partial derivatives (A, B, C, D) of the system's f and g at (x, u).

        Assembled from each block kernel's ``jacobian`` through the
        connection maps by the chain rule, blocks in signal order (each
        feedthrough block after its sources).  As exact as the kernels'
        Jacobians (see :meth:`wingctl.blocks.observer.EKFKernel.jacobian`).

        Parameters
        ----------
        x : array_like (nstates,)
            State.
        u : array_like (ninputs,)
            System input.

        Returns
        -------
        A, B, C, D : ndarray
            df/dx, df/du, dg/dx, dg/du.

        Raises
        ------
        NotImplementedError
            If a block has no ``jacobian`` (see :attr:`has_jacobian`).
        """
        if not self.has_jacobian:
            raise NotImplementedError(
                f"{self.name!r} has no exact Jacobian: "
                + (self.flat_reason or "a block kernel has no jacobian()")
            )
        xl = np.asarray(x, dtype=float).ravel().tolist()
        ul = np.asarray(u, dtype=float).ravel().tolist()
        _y, ub = self._signals(xl, ul)
        n = self.nstates
        S_y, S_u, sel = self._selections()
        n_y, n_i = S_y.shape[1], S_y.shape[0]
        A = np.zeros((n, n))
        Bb = np.zeros((n, n_i))
        Cb = np.zeros((n_y, n))
        Db = np.zeros((n_y, n_i))
        for b, k in enumerate(self._k):
            if not hasattr(k, "jacobian"):
                continue  # a source block (no states, no inputs): all zero
            x0, x1 = self._xslice[b]
            y0, y1 = self._yslice[b]
            i0 = self._in_off[b]
            i1 = i0 + self.syslist[b].ninputs
            Aj, Bj, Cj, Dj = k.jacobian(xl[x0:x1], ub[b])
            if x1 > x0:
                A[x0:x1, x0:x1] = Aj
                Bb[x0:x1, i0:i1] = Bj
                Cb[y0:y1, x0:x1] = Cj
            Db[y0:y1, i0:i1] = Dj
        # y = Cb x + Db ub, ub = S_y y + S_u u; the feedthrough graph is acyclic, so
        # I - Db S_y is unit triangular in signal order (invertible)
        Mi = np.eye(n_y) - Db @ S_y
        dYx = np.linalg.solve(Mi, Cb)
        dYu = np.linalg.solve(Mi, Db @ S_u)
        dUx = S_y @ dYx
        dUu = S_y @ dYu + S_u
        A += Bb @ dUx
        B = Bb @ dUu
        C = sel @ np.vstack([dYx, dUx])
        D = sel @ np.vstack([dYu, dUu])
        return A, B, C, D

    def _selections(self):
        """(S_y, S_u, sel): block inputs from block outputs and system inputs; outputs."""
        cached = getattr(self, "_sel", None)
        if cached is not None:
            return cached
        n_i = sum(sub.ninputs for sub in self.syslist)
        S_y = np.zeros((n_i, self._n_out))
        S_u = np.zeros((n_i, self.ninputs))
        for b in range(len(self._k)):
            for r, (kind, i) in enumerate(self._feeds[b]):
                if kind == "y":
                    S_y[self._in_off[b] + r, i] = 1.0
                elif kind == "u":
                    S_u[self._in_off[b] + r, i] = 1.0
        sel = np.zeros((len(self._outs), self._n_out + n_i))
        for r, i in enumerate(self._outs):
            sel[r, i] = 1.0
        self._sel = (S_y, S_u, sel)
        return self._sel

    def linearize(self, x0, u0=None, t=0, params=None, eps=1e-6, copy_names=False, **kwargs):
        """Linearisation at (x0, u0) from the exact :meth:`jacobian` when available.

        Same signature and result as python-control's
        ``NonlinearIOSystem.linearize`` (which ``control.linearize`` calls), but
        without finite differences: ``eps`` is ignored unless the system falls
        back to python-control's numerical linearisation (no exact Jacobian).
        """
        if not self.has_jacobian:
            return super().linearize(
                x0, u0, t=t, params=params, eps=eps, copy_names=copy_names, **kwargs
            )
        reject_params(self.name, params)
        if isinstance(x0, ct.OperatingPoint):
            u0 = x0.inputs if u0 is None else u0
            x0 = x0.states
        x = np.broadcast_to(np.asarray(x0, dtype=float), (self.nstates,))
        u = np.broadcast_to(np.asarray(0.0 if u0 is None else u0, dtype=float), (self.ninputs,))
        A, B, C, D = self.jacobian(x, u)
        lin = ct.StateSpace(A, B, C, D, self.dt, remove_useless_states=False)
        if copy_names:
            lin._copy_names(self, prefix_suffix_name="linearized")
        return ct.StateSpace(lin, **kwargs)

    def _update_params(self, params):
        reject_params(self.name, params)
        super()._update_params(params)


def interconnect(syslist, **kwargs) -> FlatInterconnect:
    """``ct.interconnect(syslist, **kwargs)``, evaluated block by block in signal order.

    Parameters
    ----------
    syslist : list of control.NonlinearIOSystem
        The blocks.
    **kwargs
        Passed to :func:`control.interconnect` (``inputs``, ``outputs``,
        ``connections``, ``name``, ...).

    Returns
    -------
    FlatInterconnect
        A ``ct.InterconnectedSystem`` (same subsystems, signals and connection
        table).  ``.flat`` tells whether the direct evaluation is in use.
    """
    sys = ct.interconnect(syslist, **kwargs)
    sys.__class__ = FlatInterconnect
    sys._compile()
    return sys
