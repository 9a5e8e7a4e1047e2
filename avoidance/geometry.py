"""Planar geometry shared by mapping, navigation functions, the safe controller and the metrics.

Polygons are (K, 2) float arrays of vertices in counter-clockwise order, convex unless said
otherwise (Sec. III.A: every mapped obstacle is convex). Segments are pairs of (M, 2) arrays of end
points. Functions are vectorised over points and segments because the controller evaluates them
every control step.
"""

from __future__ import annotations

import math

import numpy as np


def as_points(points: np.ndarray) -> np.ndarray:
    """View any (2,) or (N, 2) input as a float (N, 2) array."""
    if type(points) is np.ndarray and points.dtype == np.float64 and points.ndim == 2:
        return points  # the common case, without np.atleast_2d's wrapper
    return np.atleast_2d(np.asarray(points, dtype=float))


def point_segment_distance(points: np.ndarray, seg_a: np.ndarray, seg_b: np.ndarray) -> np.ndarray:
    """Euclidean distance from each point to each segment, shape (N, M).

    The true distance to the segment: the projection parameter is clamped to [0, 1], so beyond an end
    point the distance is to that end point, not to the infinite line.
    """
    p = as_points(points)[:, None, :]
    a = as_points(seg_a)[None, :, :]
    ab = as_points(seg_b)[None, :, :] - a
    length2 = np.maximum(np.einsum("...i,...i", ab, ab), 1e-300)
    t = np.minimum(np.maximum(np.einsum("...i,...i", p - a, ab) / length2, 0.0), 1.0)  # np.clip, minus its wrapper
    closest = a + t[..., None] * ab
    return np.linalg.norm(p - closest, axis=-1)


def polygon_edges(vertices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The polygon's edges as segments (start points, end points), each (K, 2)."""
    v = as_points(vertices)
    return v, np.concatenate((v[1:], v[:1]))  # np.roll's generality costs 10x on these small arrays


def polygons_edges(polygons: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """All edges of several polygons stacked, the line segments the navigation function uses."""
    if not polygons:
        return np.zeros((0, 2)), np.zeros((0, 2))
    starts, ends = zip(*(polygon_edges(p) for p in polygons), strict=True)
    return np.concatenate(starts), np.concatenate(ends)


def convex_hull(points: np.ndarray) -> np.ndarray:
    """Convex hull, counter-clockwise, no repeated or collinear vertices (Andrew's monotone chain).

    The fusion step of Sec. III.A replaces two close obstacles by the hull of their union. Plain floats:
    a hull of a dozen vertices costs a tenth of the numpy version (np.unique over rows, per-row indexing).
    """
    pts = sorted(set(map(tuple, as_points(points).tolist())))  # unique rows, lexicographic order
    if len(pts) <= 2:
        return np.array(pts, dtype=float).reshape(-1, 2)

    def half(seq: list[tuple[float, float]]) -> list[tuple[float, float]]:
        chain: list[tuple[float, float]] = []
        for p in seq:
            while len(chain) >= 2 and _cross(chain[-2], chain[-1], p) <= 0.0:
                chain.pop()
            chain.append(p)
        return chain

    lower, upper = half(pts), half(pts[::-1])
    return np.array(lower[:-1] + upper[:-1], dtype=float)


def _cross(o, a, b) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def polygon_area(vertices: np.ndarray) -> float:
    """Signed area (positive for counter-clockwise vertices), shoelace formula."""
    v = as_points(vertices)
    x, y = v[:, 0], v[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def points_in_convex_polygon(points: np.ndarray, vertices: np.ndarray) -> np.ndarray:
    """Whether each point lies inside or on a counter-clockwise convex polygon, shape (N,)."""
    p = as_points(points)
    a, b = polygon_edges(vertices)
    edge = b - a
    rel = p[:, None, :] - a[None, :, :]
    cross = edge[None, :, 0] * rel[..., 1] - edge[None, :, 1] * rel[..., 0]
    return np.logical_and.reduce(cross >= -1e-12, axis=1)  # np.all, minus its wrapper


def point_polygon_distance(points: np.ndarray, vertices: np.ndarray) -> np.ndarray:
    """Distance from each point to a convex polygon, zero inside, shape (N,)."""
    a, b = polygon_edges(vertices)
    dist = _min(point_segment_distance(points, a, b), axis=1)
    return np.where(points_in_convex_polygon(points, vertices), 0.0, dist)


def convex_polygons_overlap(p: np.ndarray, q: np.ndarray) -> bool:
    """Separating-axis test: True when two convex polygons intersect or touch."""
    p, q = as_points(p), as_points(q)
    for poly in (p, q):
        a, b = polygon_edges(poly)
        normals_t = (b - a).T[::-1] * _FLIP  # rows (e_y, -e_x): the edge normals, transposed
        proj_p, proj_q = p @ normals_t, q @ normals_t
        if (_max(proj_p, axis=0) < _min(proj_q, axis=0)).any() or (_max(proj_q, axis=0) < _min(proj_p, axis=0)).any():
            return False
    return True


_FLIP = np.array([[1.0], [-1.0]])
_min, _max = np.minimum.reduce, np.maximum.reduce


def polygon_boxes(polygons: list[np.ndarray], vertices: np.ndarray | None = None) -> np.ndarray:
    """Bounding boxes (x0, y0, x1, y1) of the polygons, shape (K, 4), in one pass over their vertices.

    ``vertices``: the polygons' vertices stacked in order, if the caller already has them.
    """
    if not polygons:
        return np.zeros((0, 4))
    starts = np.cumsum([0] + [len(p) for p in polygons[:-1]])
    v = np.concatenate(polygons) if vertices is None else vertices
    return np.concatenate([np.minimum.reduceat(v, starts), np.maximum.reduceat(v, starts)], axis=1)


def box_distance2(points: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    """Squared distance from each point to each box (x0, y0, x1, y1), 0 inside, shape (N, K).

    A lower bound of the point's distance to anything inside the box: the cheap test before an exact one.
    """
    p = as_points(points)
    dx = np.maximum(np.maximum(boxes[None, :, 0] - p[:, None, 0], p[:, None, 0] - boxes[None, :, 2]), 0.0)
    dy = np.maximum(np.maximum(boxes[None, :, 1] - p[:, None, 1], p[:, None, 1] - boxes[None, :, 3]), 0.0)
    return dx * dx + dy * dy


def segments_intersect(
    p0: np.ndarray, p1: np.ndarray, seg_a: np.ndarray, seg_b: np.ndarray
) -> np.ndarray:
    """Whether each path segment (p0[i], p1[i]) crosses any segment (seg_a[j], seg_b[j]), shape (N,).

    Used to check a polyline (a planned path, an arc cut into chords) against obstacle edges.
    Touching and collinear overlap count as crossing: conservative, as a safety check should be.
    """
    p0, p1 = as_points(p0)[:, None, :], as_points(p1)[:, None, :]
    a, b = as_points(seg_a)[None, :, :], as_points(seg_b)[None, :, :]

    def orient(o, u, w):
        return (u[..., 0] - o[..., 0]) * (w[..., 1] - o[..., 1]) - (u[..., 1] - o[..., 1]) * (
            w[..., 0] - o[..., 0]
        )

    d1, d2 = orient(a, b, p0), orient(a, b, p1)
    d3, d4 = orient(p0, p1, a), orient(p0, p1, b)
    return np.logical_or.reduce((d1 * d2 <= 0.0) & (d3 * d4 <= 0.0), axis=1)


_NONE = np.zeros(0, dtype=np.int64)
_NONE.flags.writeable = False


class PolygonSet:
    """Convex polygons prepared once (bounding boxes, stacked edges) for fast repeated queries.

    The safe controller and the supervisor ask "how far are these points from the map?" every control
    step; the map changes every few seconds. Building this per map version, not per query, is what keeps
    the closed loop near the physics' cost. ``clearance`` agrees with ``point_polygon_distance`` (a test
    checks the two).
    """

    def __init__(self, polygons: list[np.ndarray]) -> None:
        self.polygons = [as_points(p) for p in polygons]
        n = len(self.polygons)
        counts = np.array([len(p) for p in self.polygons], dtype=np.int64)
        self._starts = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.int64) if n else np.zeros(0, np.int64)
        self._counts = counts
        if n:
            self.seg_a = np.concatenate(self.polygons)
            # Each polygon's edges end at its next vertex, the last one at its first.
            nxt = np.arange(1, len(self.seg_a) + 1)
            nxt[self._starts + counts - 1] = self._starts
            self.seg_b = self.seg_a[nxt]
        else:
            self.seg_a = self.seg_b = np.zeros((0, 2))
        self.bbox = polygon_boxes(self.polygons, self.seg_a)
        self._edge = self.seg_b - self.seg_a
        self._length2 = np.maximum(np.einsum("ij,ij->i", self._edge, self._edge), 1e-300)
        self._last = (0.0, 0.0, -math.inf)  # (x, y, distance to the nearest box) of the last full query

    def __len__(self) -> int:
        return len(self.polygons)

    def near(self, x_m: float, y_m: float, reach_m: float) -> np.ndarray:
        """Indices of the polygons whose bounding box lies within reach of a point.

        In open water most queries find nothing: the distance to the nearest box is remembered with the
        point it was measured from, and a query that moved less than that distance minus its reach is
        answered without looking (the triangle inequality).
        """
        if not len(self.polygons):
            return _NONE
        x0, y0, nearest = self._last
        if nearest - math.hypot(x_m - x0, y_m - y0) > reach_m:
            return _NONE
        b = self.bbox
        dx = np.maximum(np.maximum(b[:, 0] - x_m, x_m - b[:, 2]), 0.0)
        dy = np.maximum(np.maximum(b[:, 1] - y_m, y_m - b[:, 3]), 0.0)
        d2 = dx * dx + dy * dy
        self._last = (x_m, y_m, math.sqrt(float(_min(d2))))
        return (d2 <= reach_m * reach_m).nonzero()[0]

    def closer_than(self, points: np.ndarray, limit_m: float, indices: np.ndarray | None = None) -> bool:
        """``clearance(points, indices) < limit_m``, exactly, at a fraction of the cost for long point lists.

        A point's distance to a polygon is at least its distance to the polygon's bounding box, so only
        the (point, polygon) pairs whose box lies within the limit (plus 1 nm for rounding) can decide; a
        point inside a polygon is inside its box. The supervisor tests a whole planned path, hundreds of
        points, of which a few pass near the new obstacle.
        """
        if indices is None:
            indices = np.arange(len(self.polygons))
        if len(indices) == 0:
            return False
        p = as_points(points)
        close = box_distance2(p, self.bbox[indices]) < (limit_m + 1e-9) ** 2  # (N, K)
        rows, cols = np.flatnonzero(close.any(axis=1)), np.flatnonzero(close.any(axis=0))
        if len(rows) == 0:
            return False
        return self.clearance(p[rows], indices[cols]) < limit_m

    def clearance(self, points: np.ndarray, indices: np.ndarray | None = None) -> float:
        """Least distance from the points to the chosen polygons (all by default), 0 if a point is inside."""
        return self.clearances((points,), indices)[0]

    def clearances(self, point_sets: tuple[np.ndarray, ...], indices: np.ndarray | None = None) -> list[float]:
        """``clearance`` of each set of points, in one pass (the safe controller tests two arcs a step)."""
        if indices is None:
            indices = np.arange(len(self.polygons))
        if len(indices) == 0:
            return [math.inf] * len(point_sets)
        sets = [as_points(q) for q in point_sets]
        p = sets[0] if len(sets) == 1 else np.concatenate(sets)
        counts = self._counts[indices]
        group_starts = np.cumsum(counts) - counts  # where each chosen polygon's edges start in ``edges``
        edges = np.arange(int(counts.sum())) + np.repeat(self._starts[indices] - group_starts, counts)
        a, e = self.seg_a[edges], self._edge[edges]
        rel = p[:, None, :] - a[None, :, :]  # (N, M, 2)
        t = np.minimum(np.maximum((rel[..., 0] * e[:, 0] + rel[..., 1] * e[:, 1]) / self._length2[edges], 0.0), 1.0)
        dx = rel[..., 0] - t * e[:, 0]
        dy = rel[..., 1] - t * e[:, 1]
        d2 = _min(dx * dx + dy * dy, axis=1)  # (N,)
        cross = e[:, 0] * rel[..., 1] - e[:, 1] * rel[..., 0]  # >= 0 on the inner side of a CCW edge
        inside = (np.minimum.reduceat(cross, group_starts, axis=1) >= 0.0).any(axis=1)  # (N,)
        out, start = [], 0
        for q in sets:  # min is exact in any order: the same value as one min over the (N, M) distances
            stop = start + len(q)
            out.append(0.0 if inside[start:stop].any() else float(np.sqrt(_min(d2[start:stop]))))
            start = stop
        return out
