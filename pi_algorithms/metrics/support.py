"""Base of support: convex hull of contact points and signed distances to it (2-D, ground plane).

Coordinates are horizontal world coordinates (x, y) in metres. The hull of the K support points
of each frame (e.g. 8 sole corners) is found by gift wrapping vectorized over frames (K steps of K
candidates: O(K²) array operations, no per-frame Python loop). NaN support points are ignored (a
foot not in contact may be given as NaN corners).
"""

from __future__ import annotations

import numpy as np

#: frames per vectorized block (keeps the working arrays in cache)
_BLOCK = 4096


def signed_distance_to_hull(points: np.ndarray, polygon_points: np.ndarray,
                            tol: float = 1e-9) -> np.ndarray:
    """Signed distance of each point to the convex hull of the support points of its frame.

    Positive inside: the minimum over hull edges of the distance to the edge's line (exact for a
    convex polygon). Negative outside: minus the exact Euclidean distance to the polygon (the
    minimum distance to the hull edges as segments). On the boundary: 0. Degenerate hulls (width
    ≤ ``tol``: a segment; all points coincident: a point) have no inside: the result is minus the
    distance to the segment or point.

    Args:
        points: (N, 2) query points, or (N, Q, 2) for Q query points per frame (the hull is
            then built once for all of them), m.
        polygon_points: (N, K, 2) support points per frame, or (K, 2) for all frames, m.
        tol: length tolerance for coincident / collinear points, m.

    Returns:
        (N,) or (N, Q) signed distances, m; NaN where the point or all support points are NaN.
    """
    points = np.asarray(points, dtype=float)
    polygon = np.asarray(polygon_points, dtype=float)
    queries = points if points.ndim == 3 else points[:, None, :]
    n = len(queries)
    out = np.full(queries.shape[:2], np.nan)
    if polygon.shape[-2] == 0:  # no support points at all
        return out if points.ndim == 3 else out[:, 0]
    shared = _hull_edges(polygon[None], tol) if polygon.ndim == 2 else None
    for begin in range(0, n, _BLOCK):
        block = slice(begin, min(begin + _BLOCK, n))
        hull = shared if polygon.ndim == 2 else _hull_edges(polygon[block], tol)
        out[block] = _signed_distance(queries[block], hull, tol).T
    return out if points.ndim == 3 else out[:, 0]


def _hull_edges(poly: np.ndarray, tol: float):
    """Counter-clockwise hull edges of (M, K, 2) points by gift wrapping, vectorized over frames.

    Returns (sx, sy, ex, ey, degenerate, empty): sx, sy, ex, ey are (K, M): edge t goes from
    (sx, sy)[t] along (ex, ey)[t]; after the hull closes the remaining edges have zero length at
    the first vertex. degenerate, empty: (M,).
    """
    m, k = poly.shape[:2]
    present = np.all(np.isfinite(poly), axis=-1).T  # (K, M)
    empty = ~np.any(present, axis=0)
    px = np.where(present, poly[..., 0].T, np.inf)
    py = np.where(present, poly[..., 1].T, np.inf)
    # first vertex: lowest x, then lowest y (always a hull vertex)
    lowest = px <= np.min(px, axis=0) + tol
    first = np.argmin(np.where(lowest, py, np.inf), axis=0)
    cols = np.arange(m)
    ox = np.where(empty, 0.0, px[first, cols])
    oy = np.where(empty, 0.0, py[first, cols])
    # missing points become copies of the first vertex (never chosen as a next vertex)
    px = np.ascontiguousarray(np.where(present, px, ox))
    py = np.ascontiguousarray(np.where(present, py, oy))
    cx, cy = ox.copy(), oy.copy()
    closed = np.zeros(m, dtype=bool)
    sx, sy, ex, ey = (np.empty((k, m)) for _ in range(4))
    sx[:], sy[:], ex[:], ey[:] = ox, oy, 0.0, 0.0
    for t in range(k):
        if closed.all():
            break
        ax, ay, a_len = np.zeros(m), np.zeros(m), np.zeros(m)
        for j in range(k):
            bx, by = px[j] - cx, py[j] - cy
            b_len = np.sqrt(bx * bx + by * by)
            cross = ax * by - ay * bx
            slack = tol * np.maximum(a_len, b_len)
            # clockwise of the best so far, or collinear with it (|cross| ≤ slack) and farther
            replace = (cross < -slack) | ((cross <= slack) & (b_len > a_len + tol))
            np.copyto(ax, bx, where=replace)
            np.copyto(ay, by, where=replace)
            np.copyto(a_len, b_len, where=replace)
        ax[closed] = 0.0
        ay[closed] = 0.0
        sx[t], sy[t], ex[t], ey[t] = cx, cy, ax, ay
        cx, cy = cx + ax, cy + ay
        closed |= np.hypot(cx - ox, cy - oy) <= tol
    length = np.hypot(ex, ey)
    twice_area = np.sum(sx * ey - sy * ex, axis=0)
    degenerate = twice_area <= tol * np.sum(length, axis=0)
    return sx, sy, ex, ey, degenerate, empty


def _signed_distance(x: np.ndarray, hull, tol: float) -> np.ndarray:
    """x: (N, Q, 2) query points; hull from :func:`_hull_edges` with M = N or 1. Returns (Q, N).

    One hull edge at a time over all frames and queries (arrays of Q x N that stay in cache):
    the running minimum of the distances to the edges' lines (inside) and of the squared
    distances to the edges as segments (outside).
    """
    sx, sy, ex, ey, degenerate, empty = hull
    qx, qy = x[..., 0].T, x[..., 1].T  # (Q, N)
    length = np.sqrt(ex * ex + ey * ey)  # (K, M)
    real = length > tol
    inv_len = np.where(real, 1.0 / np.where(real, length, 1.0), 0.0)
    never = np.where(real, 0.0, np.inf)  # zero-length edges bound nothing inside
    ux, uy = ex * inv_len, ey * inv_len  # unit edge directions
    inside_dist = np.full(qx.shape, np.inf)
    outside_sq = np.full(qx.shape, np.inf)
    for edge in range(len(sx)):
        rx, ry = qx - sx[edge], qy - sy[edge]
        np.minimum(inside_dist, ux[edge] * ry - uy[edge] * rx + never[edge], out=inside_dist)
        along = np.clip((rx * ux[edge] + ry * uy[edge]) * inv_len[edge], 0.0, 1.0)
        dx, dy = rx - along * ex[edge], ry - along * ey[edge]
        np.minimum(outside_sq, dx * dx + dy * dy, out=outside_sq)
    inside = (inside_dist >= 0) & ~degenerate
    result = np.where(inside, inside_dist, -np.sqrt(outside_sq))
    undefined = ~(np.isfinite(qx) & np.isfinite(qy)) | empty
    return np.where(undefined, np.nan, result)


def convex_hull_vertices(points: np.ndarray) -> np.ndarray:
    """Vertices of the convex hull of (K, 2) points, counter-clockwise, without collinear points
    (Andrew's monotone chain; NaN rows ignored). A segment gives its 2 end points, a point 1.

    Returns:
        (M, 2) vertices, m.
    """
    pts = np.asarray(points, dtype=float)
    pts = np.unique(pts[np.all(np.isfinite(pts), axis=1)], axis=0)  # sorted by x, then y
    if len(pts) <= 2:
        return pts

    def half(sequence):
        chain: list[np.ndarray] = []
        for q in sequence:
            while len(chain) >= 2 and _cross(chain[-2], chain[-1], q) <= 0:
                chain.pop()
            chain.append(q)
        return chain

    lower, upper = half(pts), half(pts[::-1])
    hull = np.array(lower[:-1] + upper[:-1])
    return hull


def _cross(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def scale_polygon(points: np.ndarray, scale: float | np.ndarray,
                  center: np.ndarray | None = None) -> np.ndarray:
    """Scale polygon points about a centre: c + s (p − c).

    Args:
        points: (..., K, 2) points, m.
        scale: scalar, or (2,) per axis (e.g. a usable sole of 15.5/21 × 10.6/14 of the foot,
            in the axes the points are expressed in).
        center: (2,) or (..., 2); default the mean of the (non-NaN) points of each polygon.

    Returns:
        array shaped like ``points``.
    """
    pts = np.asarray(points, dtype=float)
    c = np.nanmean(pts, axis=-2) if center is None else np.asarray(center, dtype=float)
    c = c[..., None, :]
    return c + np.asarray(scale, dtype=float) * (pts - c)
