"""The compiled batch functions of CasADi's integrators, called on preallocated buffers.

:class:`BatchCall` wraps one group shape's batch function (:mod:`.group_function`) and
calls it through CasADi's buffer interface, on numpy arrays allocated once: a
plain call converts every result to Python lists, which costs more than the
integration itself.  A failed integration, which the compiled function reports
only by its return code, is raised as ``RuntimeError``.  :func:`integrate_batches`
integrates a run's groups by these calls, with each group's controls built from the
run's samples (RODAS4 reads the samples in place instead: :mod:`.run_call`).
"""

from __future__ import annotations

import threading

import casadi as ca
import numpy as np

from .run_call import Failure
from .samples import batch_calls

__all__ = ["BatchCall", "integrate_batches"]


class BatchCall:
    """One group shape's compiled batch function on preallocated buffers (module notes).

    Parameters
    ----------
    G : int
        Intervals per group.
    batch : casadi.Function
        The batch function: (z, controls, parameters) -> (z_end, X, Y, V).
    size : int
        Groups per call.
    pad : ndarray (n_ctrl,)
        The controls of a padding group (:func:`.group_function.padding_controls`),
        which fill the columns of a call's unused groups.
    n, ny : int
        States, outputs.
    """

    def __init__(self, G: int, batch: ca.Function, size: int, pad: np.ndarray, n: int, ny: int):
        n_ctrl = pad.size
        self.G, self.batch, self.size, self.n_ctrl = G, batch, size, n_ctrl
        self.z = np.zeros(n)
        self.C = np.zeros(n_ctrl * size)  # column-major: one column per group
        self._pad = np.tile(pad, size)
        # mapaccum maps every non-accumulated input: one parameter column per group
        self.pp = np.zeros(batch.size1_in(2) * size)
        self._pp_key: bytes | None = None
        self.zend = np.zeros(n * size)
        self.X = np.zeros(n * G * size)
        self.Y = np.zeros(ny * G * size)
        self.V = np.zeros(ny * G * size)
        self._lock = threading.Lock()
        self._buf, self._eval = batch.buffer()
        for i, a in enumerate((self.z, self.C, self.pp)):
            self._buf.set_arg(i, memoryview(a))
        for i, a in enumerate((self.zend, self.X, self.Y, self.V)):
            self._buf.set_res(i, memoryview(a))

    def __call__(self, z, C, pp, used: int, X, Y, V) -> np.ndarray:
        """Integrate the batch; return z_end (n,) and write the states (n, G used) and the
        outputs and their validity (ny, G used) into ``X``, ``Y``, ``V``.

        ``C`` (n_ctrl, used) holds the controls of the ``used`` <= ``size`` groups; the
        rest of the batch is padding.  Calls from several threads are serialised (the
        buffers are shared).
        """
        with self._lock:
            return self._call(z, C, pp, used, X, Y, V)

    def _call(self, z, C, pp, used: int, X, Y, V) -> np.ndarray:
        self.z[:] = z
        k = self.n_ctrl * used
        self.C[:k] = C.ravel(order="F")
        self.C[k:] = self._pad[k:]
        key = pp.tobytes()
        if key != self._pp_key:
            self.pp[:] = np.tile(pp, self.size)
            self._pp_key = key
        self._eval()
        if self._buf.ret() != 0:
            # the compiled function reports a failed integration only by its return code
            raise RuntimeError(Failure.text)
        n, ny, k = self.z.size, self.Y.size // (self.G * self.size), self.G * used
        # Fortran-ordered buffers: the used columns are their leading part
        X[...] = self.X[: n * k].reshape((n, k), order="F")
        Y[...] = self.Y[: ny * k].reshape((ny, k), order="F")
        V[...] = self.V[: ny * k].reshape((ny, k), order="F")
        return self.zend[(used - 1) * n : used * n].copy()


def controls(t, U, Mi, M, starts, shape: BatchCall) -> np.ndarray:
    """Controls (n_ctrl, len(starts)) of the groups of one shape starting at the intervals
    ``starts`` (layout in :mod:`.group_function`), from the run's times ``t``, inputs
    ``U`` (nu, N+1), interval masks ``Mi`` and sample masks ``M``."""
    G, nu, nm = shape.G, U.shape[0], M.shape[0]
    ks = np.asarray(starts)
    C = np.empty((shape.n_ctrl, ks.size))
    C[0] = t[ks]
    C[1] = t[ks + 1] - t[ks]
    idx = ks[:, None] + np.arange(G + 1)[None, :]
    # column-major (sample by sample), as the group function reshapes it
    C[2 : 2 + nu * (G + 1)] = U[:, idx].transpose(1, 2, 0).reshape(ks.size, -1).T
    if nm:
        off = 2 + nu * (G + 1)
        idm = ks[:, None] + np.arange(G)[None, :]
        C[off : off + nm] = Mi[:, ks]
        C[off + nm :] = M[:, idm + 1].transpose(1, 2, 0).reshape(ks.size, -1).T
    return C


def integrate_batches(
    shapes: dict, t, U, M, Mi, groups, z, pp, sig, bound, X, Y, V
) -> tuple[int, Failure | None]:
    """Integrate a run's ``groups`` ((first interval, size, affine) each) by the batch
    calls of each shape (``shapes[(size, affine)]``), from the scaled state ``z``: fill
    ``X`` (physical states), ``Y``, ``V`` at the samples 1..N.  Returns the number of
    calls and the failure that stopped the run, as :class:`.run_call.RunCall` does (a
    state at or beyond ``bound`` times its scale ``sig`` diverged)."""
    N = t.size - 1
    keys = [(G, bool(affine)) for _, G, affine in groups.tolist()]
    first = groups[:, 0]
    starts: dict[tuple[int, bool], list[int]] = {}
    for k, key in enumerate(keys):
        starts.setdefault(key, []).append(k)
    ctrl = {key: controls(t, U, Mi, M, first[ks], shapes[key]) for key, ks in starts.items()}
    used = dict.fromkeys(starts, 0)
    calls, b, fail = 0, 1, None
    for i, j in batch_calls(keys, {key: s.size for key, s in shapes.items()}):
        key = keys[i]
        G, shape, n = key[0], shapes[key], j - i
        C = ctrl[key][:, used[key] : used[key] + n]  # the call pads the rest
        used[key] += n
        lo, hi = int(first[i]), int(first[j - 1]) + G  # the batch's intervals
        a, b = lo + 1, hi + 1  # its samples
        try:  # the scaled states, checked and scaled in place after the loop
            z = shape(z, C, pp, n, X[:, a:b], Y[:, a:b], V[:, a:b])
        except RuntimeError as exc:
            fail = Failure("integrator", lo, min(hi, N), str(exc).splitlines()[-1][:200])
            b = a
            break
        calls += 1
        if not np.abs(z).max() < bound:  # NaN fails the test too
            break  # the check of every sample below names the first
    Xs = X[:, 1:b]  # the samples integrated, scaled
    if not (Xs.max(initial=-np.inf) < bound and Xs.min(initial=np.inf) > -bound):
        bad = ~(np.abs(Xs) < bound)
        col = int(np.flatnonzero(bad.any(axis=0))[0])
        return calls, Failure("diverged", 1 + col, int(np.flatnonzero(bad[:, col])[0]))
    if fail is not None:
        return calls, fail
    Xs *= sig[:, None]
    return calls, None
