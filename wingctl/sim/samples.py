"""The input samples of a run: validity masks, jump samples and the groups between them.

A loop input declared ``may_drop`` is NaN where a sample is missing; the
compiled model never sees a NaN, only the value 0 and a mask (see
:mod:`wingctl.blocks.base`).  A *jump* is a sample where an input's slope
changes by more than :data:`JUMP_TOL` of its range (a noise sample, a dropout's
edge): the solver restarts there, and the samples between two jumps form one
group integrated by one call (:mod:`wingctl.sim.engine`).
"""

from __future__ import annotations

import numpy as np

from ..system.compose import LoopModel

__all__ = ["JUMP_TOL", "interval_masks", "jump_samples", "masks_of", "sample_groups"]

#: A sample is a jump when some input's second difference there exceeds this fraction
#: of the input's range over the run (module notes).
JUMP_TOL = 1e-3


def masks_of(lm: LoopModel, input_labels, U: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """NaN samples of the droppable inputs turned into validity masks.

    Returns
    -------
    (ndarray, ndarray)
        ``U`` with NaN replaced by 0, and the masks (one row per droppable input)
        on the samples.  An interval is valid only if both its ends are (a linear
        interpolation with a missing end is missing): see :func:`interval_masks`.
    """
    U = np.array(U, dtype=float)
    labels = list(input_labels)
    M = np.ones((len(lm.droppable), U.shape[1]))
    for r, name in enumerate(lm.droppable):
        row = labels.index(name)
        bad = np.isnan(U[row])
        M[r, bad] = 0.0
        U[row, bad] = 0.0
    return U, M


def interval_masks(M: np.ndarray) -> np.ndarray:
    """Mask of each interval: valid only where both end samples are."""
    return np.minimum(M[:, :-1], M[:, 1:]) if M.size else np.zeros((0, M.shape[1] - 1))


def jump_samples(t: np.ndarray, U: np.ndarray, Mi: np.ndarray) -> np.ndarray:
    """Boolean per sample: where a group must end (module notes)."""
    N = t.size - 1
    jump = np.zeros(N + 1, bool)
    if N >= 2:
        rng = np.ptp(U, axis=1) if U.size else np.zeros(0)
        d2 = np.abs(np.diff(U, 2, axis=1)) if U.size else np.zeros((0, N - 1))
        big = d2 > JUMP_TOL * np.where(rng > 0, rng, np.inf)[:, None]
        jump[1:-1] = np.any(big, axis=0) if big.size else False
        h = np.diff(t)
        jump[1:-1] |= np.abs(np.diff(h)) > 1e-9 * h[1:]
        if Mi.size:
            jump[1:-1] |= np.any(Mi[:, 1:] != Mi[:, :-1], axis=0)
    return jump


def sample_groups(jump: np.ndarray, shapes: tuple[int, ...]) -> list[tuple[int, int]]:
    """(first interval, shape) of each group: runs between jumps cut into the largest shapes
    that fit (e.g. 16, then 4, then 1 intervals)."""
    N = jump.size - 1
    # runs of intervals between jumps: [start, end)
    cuts = np.r_[0, np.flatnonzero(jump[1:N]) + 1, N]
    out = []
    for start, end in zip(cuts[:-1].tolist(), cuts[1:].tolist(), strict=True):
        k, g = start, end - start
        for shape in sorted(shapes, reverse=True):
            m = g // shape
            out += [(k + i * shape, shape) for i in range(m)]
            k += m * shape
            g -= m * shape
    return out
