"""Simulation of wingctl loops: named inputs, "trim" starts, the compiled path, checked runs.

:func:`simulate` integrates any loop of wingctl blocks on the compiled path
(:mod:`wingctl.sim.engine`) by default.  ``solver="scipy"`` runs python-control's
own ``ct.input_output_response`` on the same system instead (LSODA by default),
which is what any other python-control system gets too.  Both accept inputs by
signal name, start from ``"trim"`` (the loop's steady state, asked from its
blocks) or from named states, and run the same checks before and after
(:mod:`wingctl.sim.checks`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import control as ct
import numpy as np

from ..blocks.base import Block
from ..errors import SignalError, SimulationError
from ..system.compose import LoopModel, loop_model
from ..system.state import default_state, trim_state
from .checks import check_inputs, run_checks
from .engine import DEFAULT_SOLVER, SOLVERS, Simulator, interval_masks, masks_of
from .response import (
    Response,
    attach_findings,
    check_outputs,
    dropped_rows,
    make_response,
)
from .scipy_path import simulate_scipy
from .threads import single_threaded_blas

__all__ = ["Response", "SimulationError", "simulate", "state_scales"]


def state_scales(system) -> np.ndarray:
    """Typical magnitude of each state of a wingctl loop or block (its blocks' declarations)."""
    if isinstance(system, Block):
        return system.model.scales
    return loop_model(system).scales.copy()


def _as_loop(system):
    """A wingctl block alone becomes a one-block interconnect (same signal names)."""
    if isinstance(system, Block):
        return ct.interconnect(
            [system],
            inputs=system.input_labels,
            outputs=system.output_labels,
            states=list(system.state_labels),
            name=system.name,
        )
    return system


def _is_wingctl_loop(system) -> bool:
    return isinstance(system, ct.InterconnectedSystem) and all(
        isinstance(s, Block) for s in system.syslist
    )


def _input_array(system, t: np.ndarray, inputs: Any) -> np.ndarray:
    labels = list(system.input_labels)
    if isinstance(inputs, Mapping):
        unknown = [k for k in inputs if k not in labels]
        if unknown:
            raise SignalError(
                f"unknown input(s) {unknown} for {system.name!r}; its inputs are {labels}"
            )
        missing = [k for k in labels if k not in inputs and not k.endswith("_noise")]
        if missing:
            raise SignalError(
                f"missing input(s) {missing} for {system.name!r} (only *_noise "
                "inputs default to zero)"
            )
        U = np.zeros((len(labels), t.size))
        for i, k in enumerate(labels):
            v = np.asarray(inputs.get(k, 0.0), dtype=float)
            if v.ndim == 0 or v.shape == t.shape:
                U[i] = v
            else:
                raise SignalError(
                    f"input {k!r} has shape {v.shape}; expected a scalar or "
                    f"one value per time point ({t.size})"
                )
    else:
        U = np.asarray(0.0 if inputs is None else inputs, dtype=float)
        U = np.broadcast_to(
            U.reshape(-1, 1) if U.ndim == 1 and U.size == len(labels) and U.size != t.size else U,
            (len(labels), t.size),
        ).copy()
    return U


def _check_finite_inputs(system, t, U, droppable) -> None:
    for i, k in enumerate(system.input_labels):
        allowed = np.isnan(U[i]) if k in droppable else np.zeros(t.size, bool)
        bad = np.flatnonzero(~np.isfinite(U[i]) & ~allowed)
        if bad.size:
            raise SignalError(
                f"input {k!r} = {float(U[i, bad[0]])!r} is not finite at t = {t[bad[0]]:g} s"
            )


def _initial_state(system, lm: LoopModel | None, x0: Any, U: np.ndarray) -> np.ndarray:
    if isinstance(x0, str):
        if x0 != "trim":
            raise SignalError(f"initial_state must be an array, a mapping or 'trim', got {x0!r}")
        if lm is None:
            raise SignalError(
                f"system {system.name!r} is not a loop of wingctl blocks; 'trim' initial "
                "states are available for those"
            )
        # the steady state of the first sample, sensor noise excluded: a noise sample is a
        # zero-mean disturbance, not part of the operating point
        u0 = np.array(U[:, 0])
        for name in lm.droppable:
            u0[list(system.input_labels).index(name)] = 0.0
        return trim_state(system, u0, model=lm)
    labels = list(system.state_labels)
    if isinstance(x0, Mapping):
        out = default_state(system) if lm is not None else np.zeros(len(labels))
        for k, v in x0.items():
            if k not in labels:
                raise SignalError(f"unknown state {k!r} of {system.name!r}; states: {labels}")
            out[labels.index(k)] = float(v)
        return out
    x = np.asarray(x0, dtype=float)
    if x.ndim == 0:
        return np.full(system.nstates, float(x))
    if x.shape != (system.nstates,):
        raise SignalError(
            f"initial_state has shape {x.shape}; {system.name!r} has "
            f"{system.nstates} states {labels}"
        )
    return x.copy()


def simulate(
    system: ct.InputOutputSystem,
    t,
    inputs: Any = None,
    initial_state: Any = 0.0,
    *,
    solver: str | None = None,
    rtol: float | None = None,
    atol: float | np.ndarray | None = None,
    t_eval=None,
    params: np.ndarray | None = None,
    simulator: Simulator | None = None,
    method: str = "LSODA",
    **solve_ivp_kwargs,
) -> Response:
    """Simulate a wingctl loop (or any python-control system) with a stiff solver.

    Parameters
    ----------
    system : control.InputOutputSystem
        A loop of wingctl blocks (e.g. :func:`wingctl.closed_loop`), a single block,
        or any python-control system (which runs with ``solver="scipy"``).
    t : array_like
        Strictly increasing sample times, s.  Inputs are given on these points
        and are linear between them; outputs are returned on them unless
        ``t_eval`` says otherwise.
    inputs : mapping or array_like, optional
        Either ``{signal name: scalar or array over t}`` (every input must be
        given, except ``*_noise`` inputs which default to zero; NaN in a sensor
        noise input is a dropped sample), or an array of shape (ninputs, len(t)) /
        (ninputs,) as python-control takes.
    initial_state : array_like, mapping or "trim"
        Initial state vector; ``{state label: value}`` (the others from the blocks'
        defaults: zero, the observer's covariance at P0); or ``"trim"``: the loop's
        steady state for the first input sample, sensor noise excluded
        (:func:`wingctl.system.trim_state`).
    solver : {"rodas4", "rosenbrock", "cvodes", "scipy"}, optional
        ``"rodas4"`` (default): the compiled path, RODAS4 in C on the input grid
        (:mod:`wingctl.sim.engine`, :mod:`wingctl.sim.rodas`); ``"rosenbrock"``: the
        same with CasADi's 8-stage Rosenbrock method; ``"cvodes"``: with SUNDIALS
        CVODES; ``"scipy"``: ``ct.input_output_response`` with
        ``solve_ivp(method=method)``.  With ``simulator``, the default is the
        simulator's own.
    rtol : float, optional
        Relative tolerance (default 1e-6: the lift is then accurate to about
        1e-6 N; with ``simulator``, the simulator's own).
    atol : float or array, optional
        Absolute tolerance; default ``rtol`` times each state's typical size
        (:func:`state_scales`).  On the compiled path it sets the state scaling.
    t_eval : array_like, optional
        Output times within ``[t[0], t[-1]]`` (default ``t``).  They are merged into
        the input grid (inputs stay linear between the original samples).
    params : ndarray, optional
        The loop's parameter vector (:meth:`wingctl.system.LoopModel.params_for`),
        to change blocks' parameters without rebuilding the loop (compiled path).
    simulator : Simulator, optional
        A compiled loop to reuse across runs (``Simulator(loop_model(loop))``).  It
        runs with its own solver and rtol: asking for others is a ValueError, as is
        a simulator of another loop (other blocks or signal counts).
    method : str
        ``solve_ivp`` method for ``solver="scipy"``.
    **solve_ivp_kwargs
        Passed to ``solve_ivp`` with ``solver="scipy"``.

    Returns
    -------
    Response
        A ``ct.TimeResponseData`` with named signals (``response.outputs``,
        ``response.states``, ``response.to_pandas()``), plus ``findings``,
        ``saturation`` and ``min_covariance_eigenvalue``.

    Raises
    ------
    SimulationError
        The solver failed or a state diverged, with the time reached.
    SignalError
        (a ValueError) for unknown/missing inputs, non-finite inputs, a bad time
        grid or a bad initial state.
    ParameterError
        For an input outside a block's declared range (alpha beyond pi/2 rad, a
        pressure command outside [P_min, P_max]) or dropouts a block cannot take.

    Warns
    -----
    SaturationWarning
        A lift reference the wing could not reach at the angle of attack.
    CovarianceWarning
        An observer covariance that is not positive definite at some time.
    EstimateRangeWarning
        An estimate that left its physical range (alpha_hat beyond pi/2).

    Examples
    --------
    >>> import numpy as np, wingctl
    >>> sys = wingctl.open_loop()
    >>> t = np.linspace(0.0, 10.0, 101)
    >>> r = wingctl.simulate(sys, t, {"P_cmd": 53582.0, "alpha": 0.0}, "trim")
    >>> round(float(r.outputs[1, -1]), 3)   # F_l, N
    0.2
    """
    with single_threaded_blas():
        return _simulate(
            system,
            t,
            inputs,
            initial_state,
            solver,
            rtol,
            atol,
            t_eval,
            params,
            simulator,
            method,
            solve_ivp_kwargs,
        )


def _simulator_options(simulator: Simulator, solver, rtol) -> tuple[str, float]:
    """The solver and rtol of a run on ``simulator``: its own; others asked are an error
    (a simulator is compiled for them: a silent new one would cost a compilation and
    hide which tolerance ran)."""
    want = (
        simulator.solver if solver is None else solver,
        simulator.rtol if rtol is None else rtol,
    )
    if want != (simulator.solver, simulator.rtol):
        raise ValueError(
            f"simulator runs solver={simulator.solver!r} at rtol={simulator.rtol:g}, but "
            f"solver={want[0]!r}, rtol={want[1]!r} was asked: omit solver and rtol to use "
            "the simulator's, or build a Simulator for them"
        )
    return want


def _check_simulator_loop(simulator: Simulator, system) -> None:
    """ValueError unless ``simulator`` was built for a loop of the same blocks and signal
    counts as ``system``."""
    lm = simulator.model
    have = (
        [s.name for s in getattr(system, "syslist", [system])],
        system.nstates,
        system.ninputs,
        system.noutputs,
    )
    built = (list(lm.names), lm.nstates, int(lm.u.numel()), int(lm.y.numel()))
    if have != built:
        raise ValueError(
            f"simulator was built for another loop (blocks {built[0]}, {built[1]} states, "
            f"{built[2]} inputs, {built[3]} outputs), not {system.name!r} (blocks "
            f"{have[0]}, {have[1]} states, {have[2]} inputs, {have[3]} outputs)"
        )


def _simulate(
    system,
    t,
    inputs,
    initial_state,
    solver,
    rtol,
    atol,
    t_eval,
    params,
    simulator,
    method,
    solve_ivp_kwargs,
):
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 2 or np.any(np.diff(t) <= 0.0) or not np.all(np.isfinite(t)):
        raise SignalError("t must be a 1-D array of at least two strictly increasing times")
    if simulator is not None:
        solver, rtol = _simulator_options(simulator, solver, rtol)
    solver = DEFAULT_SOLVER if solver is None else solver
    rtol = 1e-6 if rtol is None else rtol
    if solver not in (*SOLVERS, "scipy"):
        names = ", ".join(map(repr, (*SOLVERS, "scipy")))
        raise ValueError(f"solver must be one of {names}, got {solver!r}")
    system = _as_loop(system)
    ours = _is_wingctl_loop(system)
    if simulator is not None:
        _check_simulator_loop(simulator, system)
    lm = (simulator.model if simulator is not None else loop_model(system)) if ours else None
    U = _input_array(system, t, inputs)
    droppable = lm.droppable if lm is not None else []
    _check_finite_inputs(system, t, U, droppable)
    if lm is not None:
        U_clean, M = masks_of(lm, system.input_labels, U)
        check_inputs(lm, t, U, M)
    x0 = _initial_state(system, lm, initial_state, U)
    if not np.all(np.isfinite(x0)):
        raise SignalError(f"initial state is not finite: {x0}")
    if t_eval is not None:
        t_out = np.asarray(t_eval, dtype=float)
        if t_out.ndim != 1 or np.any(np.diff(t_out) < 0):
            raise SignalError("t_eval must be a 1-D array of increasing times")
        if t_out.size and (t_out[0] < t[0] or t_out[-1] > t[-1]):
            raise SignalError(f"t_eval must lie within [{t[0]:g}, {t[-1]:g}] s")
    else:
        t_out = None
    if solver == "scipy" or not ours:
        return simulate_scipy(system, lm, t, U, x0, t_out, rtol, atol, method, solve_ivp_kwargs)
    if solve_ivp_kwargs:
        raise ValueError(
            f"the {solver} path takes no solve_ivp options {sorted(solve_ivp_kwargs)} "
            "(use solver='scipy')"
        )
    scales = (
        lm.scales if atol is None else np.broadcast_to(np.asarray(atol, float) / rtol, x0.shape)
    )
    if simulator is None:
        simulator = Simulator(lm, rtol=rtol, solver=solver)
    grid, Ug, Mg = t, U_clean, M
    if t_out is not None:
        grid = np.union1d(t, t_out)
        Ug = np.array([np.interp(grid, t, row) for row in U_clean])
        # a new point inherits the validity of the interval it falls in
        Mg = np.array(
            [_interval_values(grid, t, interval_masks(M)[r], M[r]) for r in range(M.shape[0])]
        ).reshape(M.shape[0], grid.size)
    p = lm.p0 if params is None else np.asarray(params, float)
    run = simulator.integrate(
        grid,
        Ug,
        Mg,
        x0,
        params=p,
        scales=scales,
        name=system.name,
        state_labels=system.state_labels,
    )
    X, Y, valid, stats = run.states, run.outputs, run.valid, run.stats
    Y[valid == 0] = np.nan
    Uout = np.where(dropped_rows(system, lm, Mg), np.nan, Ug)
    check_outputs(system, grid, np.where(valid == 0, 0.0, Y), Uout, lm)
    if t_out is not None:
        idx = np.searchsorted(grid, t_out)
        grid, X, Y, Uout, Ug, Mg = (
            grid[idx],
            X[:, idx],
            Y[:, idx],
            Uout[:, idx],
            Ug[:, idx],
            Mg[:, idx],
        )
    resp = make_response(system, grid, Y, X, Uout, stats=stats)
    attach_findings(resp, run_checks(lm, resp, X, Ug, Mg, p, simulator.signals))
    return resp


def _interval_values(grid, t, mi, ms):
    """Sample masks on a refined grid: original samples keep theirs, new points their
    interval's."""
    out = np.empty(grid.size)
    k = np.clip(np.searchsorted(t, grid, side="right") - 1, 0, t.size - 2)
    out[:] = mi[k]
    on = np.isin(grid, t)
    out[on] = ms[np.searchsorted(t, grid[on])]
    return out
