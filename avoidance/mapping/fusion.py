"""Map update M <- M u O and the convex-hull fusion of close obstacles (Sec. III.A)."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from avoidance.geometry import (
    convex_hull,
    convex_polygons_overlap,
    point_segment_distance,
    points_in_convex_polygon,
    polygon_edges,
)

_min = np.minimum.reduce


def polygon_gap_m(p: np.ndarray, q: np.ndarray, vertices_only: bool = False) -> float:
    """Distance between two convex polygons, 0 when they overlap or touch.

    ``vertices_only`` gives the paper's literal test, the closest pair of vertices (its
    ||v_o - v_p||^2 < d_min is read as a distance, d_min in metres). Otherwise vertex-to-edge both
    ways, the true gap of two disjoint convex polygons.
    """
    if convex_polygons_overlap(p, q):
        return 0.0
    if vertices_only:
        return float(np.min(np.linalg.norm(p[:, None, :] - q[None, :, :], axis=-1)))
    return float(min(_min(point_segment_distance(p, *polygon_edges(q)), axis=None),
                     _min(point_segment_distance(q, *polygon_edges(p)), axis=None)))


def fuse_into(existing: list[np.ndarray], new: list[np.ndarray], fuse_distance_m: float,
              vertices_only: bool = False, covers_free: Callable[[np.ndarray], bool] | None = None
              ) -> tuple[list[np.ndarray], bool]:
    """M u O, replacing every pair that overlaps or is closer than d_min by the hull of its union.

    Each new obstacle absorbs every member of M it qualifies with, repeatedly, since a grown hull can
    reach further ones; the fixed point has no qualifying pair. A new obstacle inside one already in M
    changes nothing, so the supervisor is not told of a "new" obstacle that it already knew.

    ``covers_free(hull)`` says whether a hull would cover water known to be free (where the vehicle has
    been, or beams have passed: ``free_water.FreeWater``); such a hull is not formed and the pair stays
    two obstacles, which may then overlap. The paper warns that the hull of a concave obstacle
    over-estimates it and "may result in blocking an existing path"; inside a U or a cup it does worse:
    it swallows the vehicle, and then no manoeuvre and no path is clear of the map (measured on the
    `concave` suite, ideal plant: 4 of 10 seeds collided that way).
    Returns (the new M, whether it changed). Polygons are convex and CCW.
    """
    result, _, changed = fuse_into_boxed(existing, [_bbox(m) for m in existing], new, fuse_distance_m,
                                         vertices_only, covers_free)
    return result, changed


Box = tuple[float, float, float, float]


def fuse_into_boxed(existing: list[np.ndarray], existing_boxes: list[Box], new: list[np.ndarray],
                    fuse_distance_m: float, vertices_only: bool = False,
                    covers_free: Callable[[np.ndarray], bool] | None = None
                    ) -> tuple[list[np.ndarray], list[Box], bool]:
    """``fuse_into`` with M's bounding boxes kept by the caller (the mapper fuses several times a second
    into tens of obstacles, and recomputing their boxes each time cost as much as the fusion itself).
    Returns (the new M, its boxes, whether it changed)."""
    result = list(existing)
    boxes = list(existing_boxes)  # cheap reject: most pairs are far apart
    changed = False
    for poly in new:
        poly = convex_hull(poly)
        if len(poly) < 3:
            continue
        box = _bbox(poly)
        if any(_bbox_gap(box, b) == 0.0 and np.logical_and.reduce(points_in_convex_polygon(poly, m))
               for m, b in zip(result, boxes, strict=True)):
            continue
        refused: set[int] = set()  # indices (into the current result) whose hull with poly covers free water
        while True:
            close = [i for i, (m, b) in enumerate(zip(result, boxes, strict=True))
                     if i not in refused and _bbox_gap(box, b) <= fuse_distance_m
                     and _qualifies(poly, m, fuse_distance_m, vertices_only)]
            if not close:
                break
            i = close[0]  # one at a time, so a refusal blocks only the pair that covers free water
            hull = convex_hull(np.vstack([poly, result[i]]))
            if covers_free is not None and covers_free(hull):
                refused.add(i)
                continue
            poly, box = hull, _bbox(hull)
            del result[i], boxes[i]
            refused = {j - (j > i) for j in refused}
        result.append(poly)
        boxes.append(box)
        changed = True
    return result, boxes, changed


def covers_points(polygon: np.ndarray, points: np.ndarray) -> bool:
    """Whether any point lies strictly inside the convex polygon (bounding box first)."""
    lo, hi = polygon.min(axis=0), polygon.max(axis=0)
    near = points[np.all((points > lo) & (points < hi), axis=1)]
    if len(near) == 0:
        return False
    a, b = polygon_edges(polygon)
    edge = b - a
    rel = near[:, None, :] - a[None, :, :]
    cross = edge[None, :, 0] * rel[..., 1] - edge[None, :, 1] * rel[..., 0]
    return bool(np.any(np.all(cross > 0.0, axis=1)))


def _qualifies(p: np.ndarray, q: np.ndarray, fuse_distance_m: float, vertices_only: bool) -> bool:
    """Overlap, or closer than d_min (d_min = 0: overlap or touch only)."""
    gap = polygon_gap_m(p, q, vertices_only)
    return gap < fuse_distance_m or (gap == 0.0 and convex_polygons_overlap(p, q))


def _bbox(p: np.ndarray) -> Box:
    (x0, y0), (x1, y1) = np.minimum.reduce(p).tolist(), np.maximum.reduce(p).tolist()
    return (x0, y0, x1, y1)


def _bbox_gap(a: tuple[float, float, float, float], b: tuple[float, float, float, float]) -> float:
    """Distance between two boxes: a lower bound of the polygons' distance (and of the vertex distance)."""
    dx = max(a[0] - b[2], b[0] - a[2], 0.0)
    dy = max(a[1] - b[3], b[1] - a[3], 0.0)
    return math.hypot(dx, dy)
