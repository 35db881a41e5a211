"""The scalable solver's local search on an open path: 2-opt and Or-opt moves with
candidate lists and don't-look bits, and iterated local search with local double-bridge
kicks (the pure-Python reference of :mod:`sedmag.planning.ordering.tour_kernels`).
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from sedmag.planning.ordering.oracle import DistanceOracle

_KICK_SPAN = 30  # a kick rearranges a window of this many consecutive path positions


class PathTour:
    """An open path with a fixed first node, improved by 2-opt and Or-opt moves.

    ``tour[0]`` (the root) never moves; the path end is free. ``pos[v]`` is ``v``'s index.
    """

    def __init__(self, tour: list[int], oracle: DistanceOracle, cand: list[list[int]],
                 eps: float) -> None:
        self.tour = tour
        self.n = len(tour)
        self.pos = [0] * self.n
        for i, v in enumerate(tour):
            self.pos[v] = i
        self.d = oracle
        self.cand = cand
        self.eps = eps
        self.moves = 0
        self.length_m = self.length()  # kept up to date by every move and kick

    # -- helpers -------------------------------------------------------------------------

    def length(self) -> float:
        """Planned length of the path, m."""
        t, d = self.tour, self.d
        return math.fsum(d(t[i], t[i + 1]) for i in range(self.n - 1))

    def _reverse(self, lo: int, hi: int) -> None:
        """Reverse ``tour[lo..hi]`` (inclusive) in place."""
        t, pos = self.tour, self.pos
        t[lo : hi + 1] = t[lo : hi + 1][::-1]
        for k in range(lo, hi + 1):
            pos[t[k]] = k

    def _move_segment(self, s: int, e: int, q: int, reverse: bool) -> None:
        """Move ``tour[s..e]`` between ``tour[q]`` and ``tour[q+1]`` (``q`` outside it)."""
        t, pos = self.tour, self.pos
        seg = t[s : e + 1]
        if reverse:
            seg.reverse()
        if q > e:
            lo, hi = s, q
            new = t[e + 1 : q + 1] + seg
        else:
            lo, hi = q + 1, e
            new = seg + t[q + 1 : s]
        t[lo : hi + 1] = new
        for k in range(lo, hi + 1):
            pos[t[k]] = k

    # -- moves ---------------------------------------------------------------------------

    def _two_opt(self, a: int) -> list[int] | None:
        """Try an improving 2-opt move adding edge ``(a, c)`` for a candidate ``c``."""
        t, pos, n, d, eps = self.tour, self.pos, self.n, self.d, self.eps
        i = pos[a]
        # successor variant: (a, sa), (c, sc) -> (a, c), (sa, sc)
        if i + 1 < n:
            sa = t[i + 1]
            d_a = d(a, sa)
            for c in self.cand[a]:
                dac = d(c, a)
                if dac >= d_a - eps:
                    break
                j = pos[c]
                if j == i + 1 or j + 1 == i:
                    continue
                if j + 1 < n:
                    sc = t[j + 1]
                    d_c = d(c, sc)
                    new = d.upto(sa, sc, d_a + d_c - dac - eps)
                    if d_a + d_c - dac - new > eps:
                        lo, hi = (i + 1, j) if i < j else (j + 1, i)
                        self._reverse(lo, hi)
                        self.length_m -= d_a + d_c - dac - new
                        return [a, sa, c, sc]
                elif i < j:  # c is the path end: reverse the suffix after a
                    self._reverse(i + 1, j)
                    self.length_m -= d_a - dac
                    return [a, sa, c]
        # a is the path end and c earlier: reverse the suffix after c
        else:
            for c in self.cand[a]:
                j = pos[c]
                if j + 1 >= i:
                    continue
                sc = t[j + 1]
                gain = d(c, sc) - d(c, a)
                if gain > eps:
                    self._reverse(j + 1, i)
                    self.length_m -= gain
                    return [a, c, sc]
        # predecessor variant: (pa, a), (pc, c) -> (a, c), (pa, pc)
        if i >= 1:
            pa = t[i - 1]
            d_a = d(pa, a)
            for c in self.cand[a]:
                dac = d(c, a)
                if dac >= d_a - eps:
                    break
                j = pos[c]
                if j == 0 or j == i - 1 or j - 1 == i:
                    continue
                pc = t[j - 1]
                d_c = d(pc, c)
                new = d.upto(pa, pc, d_a + d_c - dac - eps)
                if d_a + d_c - dac - new > eps:
                    lo, hi = (i, j - 1) if i < j else (j, i - 1)
                    self._reverse(lo, hi)
                    self.length_m -= d_a + d_c - dac - new
                    return [a, pa, c, pc]
        return None

    def _or_opt(self, a: int) -> list[int] | None:
        """Try moving a segment of 1-3 nodes ending at ``a`` next to one of its candidates."""
        t, pos, n, d, eps = self.tour, self.pos, self.n, self.d, self.eps
        i = pos[a]
        spans = ((i, i), (i, i + 1), (i - 1, i), (i, i + 2), (i - 2, i))
        for s, e in spans:
            if s < 1 or e >= n:
                continue
            p, first, last = t[s - 1], t[s], t[e]
            if e + 1 < n:
                nx = t[e + 1]
                through = d(p, first) + d(last, nx)
                removed = through - d.upto(p, nx, through - eps)
            else:
                nx = -1
                removed = d(p, first)
            if removed <= eps:
                continue
            other = last if a == first else first
            for c in self.cand[a]:
                dac = d(c, a)
                if dac >= removed - eps:
                    break
                j = pos[c]
                if s <= j <= e:
                    continue
                # insert between c and its successor, a next to c
                if c != p:
                    if j + 1 < n:
                        sc = t[j + 1]
                        base = dac - d(c, sc)
                        add = base + d.upto(other, sc, removed - base - eps)
                    else:
                        sc = -1
                        add = dac
                    if removed - add > eps:
                        self._move_segment(s, e, j, reverse=(a != first))
                        self.length_m -= removed - add
                        return [p, nx, c, sc, first, last]
                # insert between c's predecessor and c, a next to c
                if j >= 1 and c != nx:
                    pc = t[j - 1]
                    base = dac - d(pc, c)
                    add = base + d.upto(pc, other, removed - base - eps)
                    if removed - add > eps:
                        self._move_segment(s, e, j - 1, reverse=(a != last))
                        self.length_m -= removed - add
                        return [p, nx, c, pc, first, last]
        return None

    def optimize(self, queue: deque[int]) -> None:
        """Apply improving moves until no node in ``queue`` (don't-look bits) has one."""
        in_queue = [False] * self.n
        for v in queue:
            in_queue[v] = True
        while queue:
            a = queue.popleft()
            in_queue[a] = False
            touched = self._two_opt(a) or self._or_opt(a)
            if touched is None:
                continue
            self.moves += 1
            for v in touched:
                if v >= 0 and not in_queue[v]:
                    in_queue[v] = True
                    queue.append(v)
            if not in_queue[a]:
                in_queue[a] = True
                queue.append(a)

    def kick(self, rng: np.random.Generator, span: int) -> list[int]:
        """Random local double bridge ``A B C D -> A C B D``; returns the touched nodes.

        ``B`` and ``C`` are consecutive segments within ``span`` positions of each other
        (``D`` may be empty, which also moves the path end).
        """
        n, t, d = self.n, self.tour, self.d
        span = min(span, n - 1)
        start = 1 + int(rng.integers(0, n - span)) if n - 1 > span else 1
        cuts = np.sort(rng.choice(np.arange(start, start + span + 1), size=3, replace=False))
        p1, p2, p3 = (int(x) for x in cuts)
        if p3 - p2 < 1 or p2 - p1 < 1:
            return []
        before = d(t[p1 - 1], t[p1]) + d(t[p2 - 1], t[p2])
        after = d(t[p1 - 1], t[p2]) + d(t[p3 - 1], t[p1])
        if p3 < n:
            before += d(t[p3 - 1], t[p3])
            after += d(t[p2 - 1], t[p3])
        touched = [t[p1 - 1], t[p1], t[p2 - 1], t[p2], t[p3 - 1]]
        if p3 < n:
            touched.append(t[p3])
        t[p1:p3] = t[p2:p3] + t[p1:p2]
        for k in range(p1, p3):
            self.pos[t[k]] = k
        self.length_m += after - before
        return touched


def draw_kicks(rng: np.random.Generator, n: int, kicks: int) -> np.ndarray:
    """The cut positions of ``kicks`` local double-bridge kicks, ``(kicks, 3)`` sorted:
    the draws :meth:`PathTour.kick` makes, in the same order (they do not depend on
    the path, so they can be made up front)."""
    span = min(max(3, min(n - 1, _KICK_SPAN)), n - 1)
    out = np.empty((kicks, 3), dtype=np.int64)
    for r in range(kicks):
        start = 1 + int(rng.integers(0, n - span)) if n - 1 > span else 1
        out[r] = np.sort(rng.choice(np.arange(start, start + span + 1), size=3,
                                    replace=False))
    return out


def iterated_local_search(path: PathTour, rng: np.random.Generator, kicks: int) -> None:
    """Kick-and-repair loop on ``path``, keeping the best path found (in place)."""
    span = max(3, min(path.n - 1, _KICK_SPAN))
    for _ in range(kicks):
        saved = path.tour[:], path.pos[:], path.length_m
        touched = path.kick(rng, span)
        if not touched:
            continue
        path.optimize(deque(touched))
        if path.length_m >= saved[2] - path.eps:
            path.tour, path.pos, path.length_m = saved
