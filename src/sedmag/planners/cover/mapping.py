"""The map before the flight: a relative layout of the network from the Hello tables,
anchored to the world by the sensors that localized from the opening beacons.

1. *Landmark MDS* over the graph's shortest-path distances (Dijkstra on the RSS link
   lengths): ``L`` landmarks by farthest-point sampling, classical MDS of their
   ``L x L`` distances (``B = -1/2 J D^2 J``, the two leading eigenpairs), every other
   sensor triangulated from its distances to the landmarks (de Silva and Tenenbaum,
   2004): ``x = -1/2 Lambda^{-1/2} V^T (delta_x - mean_j delta_j)``. Linear in ``N``
   for a fixed ``L``.
2. *Stress majorization* (SMACOF's Guttman transform restricted to the graph's edges):
   ``x_i <- mean_j (x_j + l_ij (x_i - x_j) / |x_i - x_j|)`` over the neighbours ``j`` of
   ``i`` with estimated link length ``l_ij``; sensors with a known position (``pinned``)
   stay where they are, so the map bends to every estimate the drone has learned.
3. *Anchoring*: the similarity ``y = s R x + t`` (``R`` orthogonal, reflection allowed)
   that best maps the anchors' map positions to their reported estimates (Umeyama, 1991).

Everything here reads only the neighbour tables and estimates sensors reported.
"""

from __future__ import annotations

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components, dijkstra

__all__ = ["landmark_mds", "stress_refine", "similarity_fit", "apply_similarity",
           "link_residuals", "relative_map"]


def landmark_mds(g: csr_matrix, landmarks: int = 40, seed_node: int = 0) -> np.ndarray:
    """(n, 2) relative positions of a connected graph ``g`` (link lengths, m) by landmark
    MDS over its shortest-path distances (see the module notes)."""
    n = g.shape[0]
    if n == 1:
        return np.zeros((1, 2))
    count = min(landmarks, n)
    chosen = [int(seed_node)]
    rows = [dijkstra(g, directed=False, indices=chosen[0])]
    nearest = rows[0].copy()
    for _ in range(count - 1):
        nxt = int(np.argmax(np.where(np.isfinite(nearest), nearest, -1.0)))
        if nearest[nxt] <= 0:
            break
        chosen.append(nxt)
        rows.append(dijkstra(g, directed=False, indices=nxt))
        nearest = np.minimum(nearest, rows[-1])
    d = np.asarray(rows)  # (L, n)
    d = np.where(np.isfinite(d), d, np.nanmax(d[np.isfinite(d)]))
    d2 = d * d
    sub = d2[:, chosen]  # (L, L)
    k = sub.shape[0]
    if k < 3:
        out = np.zeros((n, 2))
        out[:, 0] = d[0]
        return out
    j = np.eye(k) - 1.0 / k
    b = -0.5 * j @ sub @ j
    vals, vecs = np.linalg.eigh(b)
    top = np.argsort(vals)[::-1][:2]
    lam = np.maximum(vals[top], 1e-9)
    pinv = vecs[:, top].T / np.sqrt(lam)[:, None]  # (2, L)
    mean = sub.mean(axis=1)
    return np.asarray((-0.5 * pinv @ (d2 - mean[:, None])).T)


def stress_refine(g: csr_matrix, x: np.ndarray, pinned: np.ndarray | None = None,
                  iterations: int = 40) -> np.ndarray:
    """Positions after ``iterations`` Jacobi steps of edge-restricted stress majorization
    (see the module notes); rows of ``pinned`` stay fixed."""
    coo = g.tocoo()
    a, b, length = coo.row, coo.col, coo.data
    n = x.shape[0]
    deg = np.bincount(a, minlength=n).astype(float)
    free = deg > 0 if pinned is None else (deg > 0) & ~pinned
    x = x.astype(float).copy()
    for _ in range(iterations):
        diff = x[a] - x[b]
        norm = np.linalg.norm(diff, axis=1)
        unit = np.where(norm[:, None] > 1e-9, diff / np.maximum(norm, 1e-9)[:, None], 0.0)
        target = x[b] + length[:, None] * unit
        new = np.stack([np.bincount(a, weights=target[:, c], minlength=n) for c in (0, 1)],
                       axis=1) / np.maximum(deg, 1.0)[:, None]
        x[free] = new[free]
    return x


def link_residuals(g: csr_matrix, x: np.ndarray) -> np.ndarray:
    """(n,) RMS over each sensor's links of ``|x_i - x_j| - l_ij``, m (0 without links)."""
    coo = g.tocoo()
    r = np.linalg.norm(x[coo.row] - x[coo.col], axis=1) - coo.data
    n = x.shape[0]
    deg = np.bincount(coo.row, minlength=n)
    ss = np.bincount(coo.row, weights=r * r, minlength=n)
    return np.sqrt(ss / np.maximum(deg, 1))


def similarity_fit(src: np.ndarray, dst: np.ndarray) -> tuple[float, np.ndarray, np.ndarray]:
    """``(s, R, t)`` minimizing ``sum |s R src_i + t - dst_i|^2`` (reflection allowed)."""
    mu_s, mu_d = src.mean(axis=0), dst.mean(axis=0)
    a, b = src - mu_s, dst - mu_d
    u, sv, vt = np.linalg.svd(b.T @ a)
    r = u @ vt
    var = float((a * a).sum())
    s = float(sv.sum() / var) if var > 1e-12 else 1.0
    return s, r, mu_d - s * (r @ mu_s)


def apply_similarity(fit: tuple[float, np.ndarray, np.ndarray], x: np.ndarray) -> np.ndarray:
    """``s R x + t`` row by row."""
    s, r, t = fit
    return np.asarray(s * x @ r.T + t)


def relative_map(g: csr_matrix, landmarks: int = 40, iterations: int = 40) -> np.ndarray:
    """(n, 2) relative layout of every connected component of ``g`` (each in its own
    frame; a component is placed only by its own anchors)."""
    n = g.shape[0]
    out = np.zeros((n, 2))
    count, label = connected_components(g, directed=False)
    for c in range(count):
        idx = np.flatnonzero(label == c)
        if idx.size < 2:
            continue
        sub = g[idx][:, idx]
        x = landmark_mds(sub, landmarks)
        out[idx] = stress_refine(sub, x, iterations=iterations)
    return out
