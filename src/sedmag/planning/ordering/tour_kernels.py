"""Compiled (numba) local search of the sparse visiting-order solver: 2-opt and Or-opt
with candidate lists and don't-look bits, then iterated local search with local
double-bridge kicks, over the distance oracle of
:mod:`sedmag.planning.ordering.oracle_kernels`. Move for move the pure-Python
:class:`~sedmag.planning.ordering.tour.PathTour`; the tests compare the two.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from sedmag.planning.ordering.oracle_kernels import distance, distance_upto, jit

__all__ = ["improve"]

@jit
def _reverse(t: np.ndarray, pos: np.ndarray, lo: int, hi: int) -> None:
    t[lo:hi + 1] = t[lo:hi + 1][::-1].copy()
    for k in range(lo, hi + 1):
        pos[t[k]] = k


@jit
def _move_segment(t: np.ndarray, pos: np.ndarray, s: int, e: int, q: int,
                  reverse: bool) -> None:
    seg = t[s:e + 1].copy()
    if reverse:
        seg = seg[::-1].copy()
    if q > e:
        lo, hi = s, q
        new = np.concatenate((t[e + 1:q + 1], seg))
    else:
        lo, hi = q + 1, e
        new = np.concatenate((seg, t[q + 1:s]))
    t[lo:hi + 1] = new
    for k in range(lo, hi + 1):
        pos[t[k]] = k


@jit
def _two_opt(orc: Any, t: np.ndarray, pos: np.ndarray, cp: np.ndarray, ci: np.ndarray,
             eps: float, a: int, touched: np.ndarray) -> tuple[int, float]:
    """``_PathTour._two_opt``: (number of touched nodes, length decrease); 0: no move."""
    n = t.shape[0]
    i = pos[a]
    if i + 1 < n:
        sa = t[i + 1]
        d_a = distance(orc, a, sa)
        for k in range(cp[a], cp[a + 1]):
            c = ci[k]
            dac = distance(orc, c, a)
            if dac >= d_a - eps:
                break
            j = pos[c]
            if j == i + 1 or j + 1 == i:
                continue
            if j + 1 < n:
                sc = t[j + 1]
                d_c = distance(orc, c, sc)
                new = distance_upto(orc, sa, sc, d_a + d_c - dac - eps)
                if d_a + d_c - dac - new > eps:
                    if i < j:
                        _reverse(t, pos, i + 1, j)
                    else:
                        _reverse(t, pos, j + 1, i)
                    touched[0], touched[1], touched[2], touched[3] = a, sa, c, sc
                    return 4, d_a + d_c - dac - new
            elif i < j:
                _reverse(t, pos, i + 1, j)
                touched[0], touched[1], touched[2] = a, sa, c
                return 3, d_a - dac
    else:
        for k in range(cp[a], cp[a + 1]):
            c = ci[k]
            j = pos[c]
            if j + 1 >= i:
                continue
            sc = t[j + 1]
            gain = distance(orc, c, sc) - distance(orc, c, a)
            if gain > eps:
                _reverse(t, pos, j + 1, i)
                touched[0], touched[1], touched[2] = a, c, sc
                return 3, gain
    if i >= 1:
        pa = t[i - 1]
        d_a = distance(orc, pa, a)
        for k in range(cp[a], cp[a + 1]):
            c = ci[k]
            dac = distance(orc, c, a)
            if dac >= d_a - eps:
                break
            j = pos[c]
            if j == 0 or j == i - 1 or j - 1 == i:
                continue
            pc = t[j - 1]
            d_c = distance(orc, pc, c)
            new = distance_upto(orc, pa, pc, d_a + d_c - dac - eps)
            if d_a + d_c - dac - new > eps:
                if i < j:
                    _reverse(t, pos, i, j - 1)
                else:
                    _reverse(t, pos, j, i - 1)
                touched[0], touched[1], touched[2], touched[3] = a, pa, c, pc
                return 4, d_a + d_c - dac - new
    return 0, 0.0


@jit
def _or_opt(orc: Any, t: np.ndarray, pos: np.ndarray, cp: np.ndarray, ci: np.ndarray,
            eps: float, a: int, touched: np.ndarray) -> tuple[int, float]:
    """``_PathTour._or_opt``: (number of touched nodes, length decrease); 0: no move."""
    n = t.shape[0]
    i = pos[a]
    for span in range(5):
        if span == 0:
            s, e = i, i
        elif span == 1:
            s, e = i, i + 1
        elif span == 2:
            s, e = i - 1, i
        elif span == 3:
            s, e = i, i + 2
        else:
            s, e = i - 2, i
        if s < 1 or e >= n:
            continue
        p, first, last = t[s - 1], t[s], t[e]
        if e + 1 < n:
            nx = t[e + 1]
            through = distance(orc, p, first) + distance(orc, last, nx)
            removed = through - distance_upto(orc, p, nx, through - eps)
        else:
            nx = -1
            removed = distance(orc, p, first)
        if removed <= eps:
            continue
        other = last if a == first else first
        for k in range(cp[a], cp[a + 1]):
            c = ci[k]
            dac = distance(orc, c, a)
            if dac >= removed - eps:
                break
            j = pos[c]
            if s <= j <= e:
                continue
            if c != p:
                if j + 1 < n:
                    sc = t[j + 1]
                    base = dac - distance(orc, c, sc)
                    add = base + distance_upto(orc, other, sc, removed - base - eps)
                else:
                    sc = -1
                    add = dac
                if removed - add > eps:
                    _move_segment(t, pos, s, e, j, a != first)
                    touched[0], touched[1], touched[2] = p, nx, c
                    touched[3], touched[4], touched[5] = sc, first, last
                    return 6, removed - add
            if j >= 1 and c != nx:
                pc = t[j - 1]
                base = dac - distance(orc, pc, c)
                add = base + distance_upto(orc, pc, other, removed - base - eps)
                if removed - add > eps:
                    _move_segment(t, pos, s, e, j - 1, a != last)
                    touched[0], touched[1], touched[2] = p, nx, c
                    touched[3], touched[4], touched[5] = pc, first, last
                    return 6, removed - add
    return 0, 0.0


@jit
def _optimize(orc: Any, t: np.ndarray, pos: np.ndarray, cp: np.ndarray, ci: np.ndarray,
              eps: float, queue0: np.ndarray, length: float) -> tuple[float, int]:
    """``_PathTour.optimize`` from the queue ``queue0``: (new length, moves made)."""
    n = t.shape[0]
    cap = queue0.shape[0] + n + 1
    ring = np.empty(cap, dtype=np.int64)
    head = 0
    size = 0
    in_queue = np.zeros(n, dtype=np.bool_)
    for v in queue0:
        in_queue[v] = True
        ring[(head + size) % cap] = v
        size += 1
    touched = np.empty(6, dtype=np.int64)
    moves = 0
    while size:
        a = ring[head]
        head = (head + 1) % cap
        size -= 1
        in_queue[a] = False
        count, gain = _two_opt(orc, t, pos, cp, ci, eps, a, touched)
        if count == 0:
            count, gain = _or_opt(orc, t, pos, cp, ci, eps, a, touched)
        if count == 0:
            continue
        length -= gain
        moves += 1
        for m in range(count):
            v = touched[m]
            if v >= 0 and not in_queue[v]:
                in_queue[v] = True
                ring[(head + size) % cap] = v
                size += 1
        if not in_queue[a]:
            in_queue[a] = True
            ring[(head + size) % cap] = a
            size += 1
    return length, moves


@jit
def _kick(orc: Any, t: np.ndarray, pos: np.ndarray, p1: int, p2: int, p3: int,
          touched: np.ndarray) -> tuple[int, float]:
    """``_PathTour.kick`` at the cuts ``p1 < p2 < p3``: (touched count, length change)."""
    n = t.shape[0]
    if p3 - p2 < 1 or p2 - p1 < 1:
        return 0, 0.0
    before = distance(orc, t[p1 - 1], t[p1]) + distance(orc, t[p2 - 1], t[p2])
    after = distance(orc, t[p1 - 1], t[p2]) + distance(orc, t[p3 - 1], t[p1])
    if p3 < n:
        before += distance(orc, t[p3 - 1], t[p3])
        after += distance(orc, t[p2 - 1], t[p3])
    touched[0], touched[1], touched[2] = t[p1 - 1], t[p1], t[p2 - 1]
    touched[3], touched[4] = t[p2], t[p3 - 1]
    count = 5
    if p3 < n:
        touched[5] = t[p3]
        count = 6
    t[p1:p3] = np.concatenate((t[p2:p3], t[p1:p2]))
    for k in range(p1, p3):
        pos[t[k]] = k
    return count, after - before


@jit
def improve(orc: Any, tour: np.ndarray, cp: np.ndarray, ci: np.ndarray, eps: float,
            length: float, cuts: np.ndarray) -> tuple[np.ndarray, float, int]:
    """Local search from ``tour``, then the iterated local search with the pre-drawn
    kicks ``cuts`` (``(kicks, 3)`` sorted positions): (best tour, its length, moves).
    ``sedmag.planning.ordering``'s ``_PathTour.optimize`` and ``_iterated_local_search``."""
    n = tour.shape[0]
    t = tour.copy()
    pos = np.empty(n, dtype=np.int64)
    for i in range(n):
        pos[t[i]] = i
    length, moves = _optimize(orc, t, pos, cp, ci, eps, t.copy(), length)
    touched = np.empty(6, dtype=np.int64)
    for r in range(cuts.shape[0]):
        saved_t, saved_p, saved_len = t.copy(), pos.copy(), length
        count, change = _kick(orc, t, pos, cuts[r, 0], cuts[r, 1], cuts[r, 2], touched)
        if count == 0:
            continue
        length += change
        length, more = _optimize(orc, t, pos, cp, ci, eps, touched[:count].copy(), length)
        moves += more
        if length >= saved_len - eps:
            t, pos, length = saved_t, saved_p, saved_len
    return t, length, moves
