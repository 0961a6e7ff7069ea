"""One compiled batch function of the simulation engine, called on preallocated buffers.

:class:`BatchCall` wraps one group shape's batch function (:mod:`.engine`) and
calls it through CasADi's buffer interface, on numpy arrays allocated once: a
plain call converts every result to Python lists, which costs more than the
integration itself.  A failed integration, which the compiled function reports
only by its return code, is raised as ``RuntimeError``.
"""

from __future__ import annotations

import threading

import casadi as ca
import numpy as np

__all__ = ["BatchCall"]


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
            raise RuntimeError(
                "no step size met the tolerance within the step limit of a sample interval "
                "(a blow-up, or a discontinuity the solver cannot pass), or a derivative was "
                "not finite"
            )
        n, ny, k = self.z.size, self.Y.size // (self.G * self.size), self.G * used
        # Fortran-ordered buffers: the used columns are their leading part
        X[...] = self.X[: n * k].reshape((n, k), order="F")
        Y[...] = self.Y[: ny * k].reshape((ny, k), order="F")
        V[...] = self.V[: ny * k].reshape((ny, k), order="F")
        return self.zend[(used - 1) * n : used * n].copy()
