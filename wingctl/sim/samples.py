"""The input samples of a run: validity masks, jump samples and the groups between them.

A loop input declared ``may_drop`` is NaN where a sample is missing; the
compiled model never sees a NaN, only the value 0 and a mask (see
:mod:`wingctl.blocks.base`).  A *jump* is a sample where an input's slope
changes by more than :data:`JUMP_TOL` of its range (a noise sample, a dropout's
edge): the solver restarts there, and the samples between two jumps are cut into
groups, each integrated by one call (:mod:`wingctl.sim.engine`).

Within a run between jumps, a stretch where every input is affine (its second
difference below :data:`AFFINE_TOL` of its scale at every interior sample: a
constant, a ramp) can be integrated as one *affine* group of many samples, whose
right-hand side needs only the group's end samples; the rest is cut into
piecewise-linear groups of 16, 4 and 1 intervals.
"""

from __future__ import annotations

from itertools import pairwise

import numpy as np

from ..system.compose import LoopModel

__all__ = [
    "AFFINE_TOL",
    "JUMP_TOL",
    "affine_kinks",
    "batch_calls",
    "breaks",
    "interval_masks",
    "jump_samples",
    "masks_of",
    "sample_groups",
]

#: A sample is a jump when some input's second difference there exceeds this fraction
#: of the input's range over the run (module notes).
JUMP_TOL = 1e-3

#: An input is affine through a sample when its second difference there is below this
#: fraction of its scale (the largest of its range and magnitude): rounding in a ramp
#: is ~1e-16.  Over an affine group of 256 intervals the straight line between the
#: group's ends then departs from the samples' interpolant by at most 256^2 / 8 times
#: this, 8e-10 of the scale, far below the integration tolerance.
AFFINE_TOL = 1e-13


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


def _differences(U: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Each input's second differences |d2| at the interior samples, its range and its
    scale (the larger of its range and its magnitude)."""
    hi, lo = U.max(axis=1), U.min(axis=1)
    rng = hi - lo
    return np.abs(np.diff(U, 2, axis=1)), rng, np.maximum(rng, np.maximum(hi, -lo))


def breaks(t: np.ndarray, U: np.ndarray, Mi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """:func:`jump_samples` and :func:`affine_kinks` of a run at once (one pass over the
    second differences)."""
    N = t.size - 1
    jump, kink = np.zeros(N + 1, bool), np.zeros(N + 1, bool)
    if N < 2:
        return jump, kink
    if U.size:
        d2, rng, scale = _differences(U)
        big = d2 > (JUMP_TOL * np.where(rng > 0, rng, np.inf))[:, None]
        jump[1:-1] = big.any(axis=0)
        kink[1:-1] = (d2 > (AFFINE_TOL * scale)[:, None]).any(axis=0)
    h = np.diff(t)
    jump[1:-1] |= np.abs(np.diff(h)) > 1e-9 * h[1:]
    if Mi.size:
        jump[1:-1] |= np.any(Mi[:, 1:] != Mi[:, :-1], axis=0)
    return jump, kink


def jump_samples(t: np.ndarray, U: np.ndarray, Mi: np.ndarray) -> np.ndarray:
    """Boolean per sample: where a group must end (module notes)."""
    return breaks(t, U, Mi)[0]


def affine_kinks(U: np.ndarray) -> np.ndarray:
    """Boolean per sample: where some input is not affine (module notes); the ends are not
    interior samples and are False."""
    return breaks(np.arange(U.shape[1], dtype=float), U, np.zeros((0, 0)))[1]


def sample_groups(
    jump: np.ndarray,
    shapes: tuple[int, ...],
    kink: np.ndarray | None = None,
    affine: tuple[int, ...] = (),
) -> np.ndarray:
    """(first interval, size, affine) of each group, one row each (int64, in order).

    Runs between jumps are cut into groups: an affine group of the largest size in
    ``affine`` wherever the next that many intervals have no ``kink`` inside, else
    the largest piecewise-linear shape in ``shapes`` that fits (e.g. 16, 4, then 1;
    ``shapes`` must hold 1).  A run where no affine group can start is cut by
    arithmetic, all such runs at once; the others are walked group by group.
    """
    N = jump.size - 1
    # (np.concatenate, not np.r_: its index machinery cost a quarter of this function)
    cuts = np.concatenate(([0], np.flatnonzero(jump[1:N]) + 1, [N]))
    pw = sorted(shapes, reverse=True)
    # where each affine size may start: it fits in its run and no kink lies inside it
    fits: list[tuple[int, np.ndarray]] = []
    start_ok = np.zeros(N + 1, bool)
    if kink is not None and affine and N >= min(affine):
        barrier = kink | jump  # an affine group lies between two of these
        barrier[[0, N]] = True
        longest = int(np.diff(np.flatnonzero(barrier)).max())
    else:
        longest = 0
    if longest >= min(affine, default=N + 1):
        ck = np.concatenate(([0], np.cumsum(kink)))  # kinks before each sample
        k = np.arange(N)
        end = cuts[np.searchsorted(cuts, k, side="right")]  # the end of k's run
        for G in sorted(affine, reverse=True):
            ok = k + G <= end
            top = np.minimum(k + G, N)
            ok &= ck[top] - ck[np.minimum(k + 1, N)] == 0
            fits.append((G, ok))
            start_ok[:N] |= ok
    starts, ends = cuts[:-1], cuts[1:]
    walked = np.flatnonzero(np.add.reduceat(start_ok[:N], starts) > 0) if N else []
    # greedy counts of each piecewise shape per run (the run's length, largest first)
    rem = ends - starts
    rem[walked] = 0  # those are walked below
    counts = np.empty((rem.size, len(pw)), dtype=np.int64)
    for c, G in enumerate(pw):
        counts[:, c], rem = np.divmod(rem, G)
    every = np.broadcast_to(np.asarray(pw, dtype=np.int64), counts.shape)
    sizes = np.repeat(every.ravel(), counts.ravel())
    flags = np.zeros(sizes.size, dtype=np.int64)
    if len(walked):
        oks = [(G, ok.tolist()) for G, ok in fits]
        at = np.cumsum(counts.sum(axis=1))  # groups before the end of each run
        pos, ins_sizes, ins_flags = [], [], []
        for r in walked.tolist():
            k, e = int(starts[r]), int(ends[r])
            while k < e:
                for G, ok in oks:
                    if ok[k]:
                        size, flag = G, 1
                        break
                else:
                    size, flag = next(G for G in pw if k + G <= e), 0
                pos.append(at[r])
                ins_sizes.append(size)
                ins_flags.append(flag)
                k += size
        sizes = np.insert(sizes, pos, ins_sizes)
        flags = np.insert(flags, pos, ins_flags)
    out = np.empty((sizes.size, 3), dtype=np.int64)
    out[:, 0] = np.cumsum(sizes) - sizes
    out[:, 1] = sizes
    out[:, 2] = flags
    return out


def batch_calls(keys: list, size: dict) -> list[tuple[int, int]]:
    """The engine's calls for the groups of a run: (first group, end group), each a
    stretch of consecutive groups of one shape (``keys[k]`` = (size, affine) of group k),
    at most ``size[shape]`` of them."""
    if not keys:
        return []
    edges = [0, *(k for k in range(1, len(keys)) if keys[k] != keys[k - 1]), len(keys)]
    out = []
    for a, b in pairwise(edges):
        step = size[keys[a]]
        out += [(i, min(i + step, b)) for i in range(a, b, step)]
    return out
