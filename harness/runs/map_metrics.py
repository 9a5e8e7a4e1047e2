"""Map-quality metrics of one episode: mapped polygons (Sec. III.A) against the true obstacles.

Pure numpy. Areas are measured on a lattice of ``resolution_m`` cells (a cell counts when its centre
is inside), which handles overlapping polygons and "farther than d from any obstacle" alike; at the
default 0.1 m the area error is below 1 % for obstacles of a few metres.
"""

from __future__ import annotations

import math

import numpy as np

from avoidance.geometry import (
    as_points,
    convex_hull,
    point_polygon_distance,
    points_in_convex_polygon,
    polygon_edges,
)

PHANTOM_DISTANCE_M = 2.0  # ~ the hull's minimum turn radius: mapped area closer than this to a real
#                           obstacle costs the vehicle little room; farther, it can close a real passage
BOUNDARY_BIN_M = 0.25  # the hit boundary is counted in pieces of this length
RESOLUTION_M = 0.1


def map_quality(true_polygons: list[np.ndarray], mapped_polygons: list[np.ndarray],
                true_hit_points: np.ndarray, *, phantom_distance_m: float = PHANTOM_DISTANCE_M,
                boundary_bin_m: float = BOUNDARY_BIN_M,
                resolution_m: float = RESOLUTION_M) -> dict[str, float | None]:
    """``map_coverage``, ``map_overapprox``, ``map_phantom_m2`` of one episode's final map.

    true_polygons: convex obstacle footprints (K_i, 2), any orientation (cylinders as 32-gons).
    mapped_polygons: the mapper's convex polygons (K_j, 2).
    true_hit_points: (N, 2) the noise-free nearest returns of the pings that echoed off an obstacle.

    - map_coverage: of the true boundary the sonar hit (the ``boundary_bin_m`` pieces of perimeter
      holding a true hit point within one bin of the boundary), the fraction whose piece centre lies
      inside a mapped polygon. None when nothing was mapped or nothing was hit.
    - map_overapprox: mapped area within ``phantom_distance_m`` of a true obstacle / the true
      obstacles' area that the map covers (areas of unions). 1 is exact, > 1 over-approximates. The
      denominator is the covered part, not the whole obstacle, so a wall seen over 5 of its 40 m is
      judged on those 5 m (``map_coverage`` says how much was seen). None when the map covers no
      true obstacle area.
    - map_phantom_m2: mapped area farther than ``phantom_distance_m`` from every true obstacle, so
      mapped area = map_overapprox x covered area + map_phantom_m2. None when nothing was mapped.
    """
    for name, value in (("phantom_distance_m", phantom_distance_m), ("boundary_bin_m", boundary_bin_m),
                        ("resolution_m", resolution_m)):
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"map_quality {name}={value!r}: must be a positive finite number; "
                             "pass e.g. the default")
    truth = [_ccw(p, "true_polygons") for p in true_polygons]
    mapped = [_ccw(p, "mapped_polygons") for p in mapped_polygons]
    if not mapped:
        return {"map_coverage": None, "map_overapprox": None, "map_phantom_m2": None}
    hits = np.asarray(true_hit_points, dtype=float).reshape(-1, 2)

    coverage = None
    pieces = _hit_boundary_pieces(truth, hits, boundary_bin_m)
    if len(pieces):
        inside = np.zeros(len(pieces), dtype=bool)
        for m in mapped:
            inside |= points_in_convex_polygon(pieces, m)
        coverage = float(inside.mean())

    cells = _union_cells(mapped, resolution_m)
    far = np.ones(len(cells), dtype=bool)
    in_truth = np.zeros(len(cells), dtype=bool)
    for t in truth:
        lo, hi = t.min(axis=0) - phantom_distance_m, t.max(axis=0) + phantom_distance_m
        idx = np.flatnonzero(np.all((cells >= lo) & (cells <= hi), axis=1))
        idx, near, inside = _decided_by_discs(cells[idx], t, phantom_distance_m, idx)
        far[near] = False
        in_truth[inside] = True
        dist = point_polygon_distance(cells[idx], t)
        far[idx] &= dist > phantom_distance_m
        in_truth[idx] |= dist == 0.0
    covered_m2 = float(in_truth.sum()) * resolution_m**2
    near_m2 = float((~far).sum()) * resolution_m**2
    return {"map_coverage": coverage, "map_overapprox": near_m2 / covered_m2 if covered_m2 > 0 else None,
            "map_phantom_m2": float(far.sum()) * resolution_m**2}


_DISC_MARGIN_M = 1e-6  # far above the rounding of distances at mission scale (~1e-14 m), far below a cell


def _decided_by_discs(points: np.ndarray, polygon: np.ndarray, distance_m: float,
                      idx: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Split ``idx`` (the indices of ``points``) by what two discs about the polygon's vertex mean c already
    decide: the polygon lies within R of c and holds the disc of radius r about it (r: c's distance to the
    nearest edge line), so a point at D from c is at least D - R and at most max(D - r, 0) from the polygon.
    Returns (the indices still to measure, those surely within ``distance_m``, those surely inside). The
    booleans equal the exact distance's (a margin of 1 um each way), and a cylinder's 32-gon (R - r =
    0.5 % of R) leaves almost nothing to measure: the exact pass was most of the episode's row time."""
    c = polygon.mean(axis=0)
    a, b = polygon_edges(polygon)
    edge = b - a
    # Signed distance of c to each edge line (positive inside a counter-clockwise polygon).
    inner = (edge[:, 0] * (c[1] - a[:, 1]) - edge[:, 1] * (c[0] - a[:, 0])) / np.hypot(edge[:, 0], edge[:, 1])
    r = max(float(inner.min()), 0.0)  # 0: a degenerate polygon, c on its boundary, no inner disc
    big_r = float(np.hypot(*(polygon - c).T).max())
    d = np.hypot(points[:, 0] - c[0], points[:, 1] - c[1])
    near = d - r < distance_m - _DISC_MARGIN_M  # the polygon is closer than distance_m
    inside = d < r - _DISC_MARGIN_M
    outside_far = d - big_r > distance_m + _DISC_MARGIN_M  # surely farther than distance_m: far stays True
    # Surely near and surely outside (d > R): not far, not in the truth; what is neither is measured.
    outside = d > big_r + _DISC_MARGIN_M
    decided = inside | outside_far | (near & outside)
    return idx[~decided], idx[near], idx[inside]


def _ccw(polygon: np.ndarray, what: str) -> np.ndarray:
    p = as_points(polygon)
    if p.ndim != 2 or p.shape[1] != 2 or len(p) < 3 or not np.all(np.isfinite(p)):
        raise ValueError(f"map_quality {what}: got an array of shape {p.shape}; each polygon must be a "
                         "finite (K >= 3, 2) array of vertices")
    return convex_hull(p)


def _hit_boundary_pieces(truth: list[np.ndarray], hits: np.ndarray, bin_m: float) -> np.ndarray:
    """Centres of the perimeter pieces that hold a hit point (hits farther than bin_m are ignored)."""
    centres = []
    for poly in truth:
        a, b = polygon_edges(poly)
        edge_len = np.linalg.norm(b - a, axis=1)
        start_s = np.concatenate([[0.0], np.cumsum(edge_len)[:-1]])
        perimeter = float(edge_len.sum())
        if len(hits) == 0 or perimeter == 0:
            continue
        # nearest point on each edge, per hit
        ab = b - a
        t = np.clip(np.einsum("nkd,kd->nk", hits[:, None, :] - a[None], ab) / np.maximum(edge_len**2, 1e-300),
                    0, 1)
        dist = np.linalg.norm(a[None] + t[..., None] * ab[None] - hits[:, None, :], axis=-1)
        k = np.argmin(dist, axis=1)
        on = dist[np.arange(len(hits)), k] <= bin_m
        s = start_s[k[on]] + t[on, k[on]] * edge_len[k[on]]
        n_bins = max(1, math.ceil(perimeter / bin_m))
        bins = np.unique(np.minimum((s / perimeter * n_bins).astype(int), n_bins - 1))
        mid_s = (bins + 0.5) * perimeter / n_bins
        e = np.searchsorted(start_s, mid_s, side="right") - 1
        centres.append(a[e] + ((mid_s - start_s[e]) / edge_len[e])[:, None] * ab[e])
    return np.concatenate(centres) if centres else np.zeros((0, 2))


def _union_cells(polygons: list[np.ndarray], resolution_m: float) -> np.ndarray:
    """Centres of the lattice cells inside any polygon, each once, shape (N, 2)."""
    keys = []
    for poly in polygons:
        lo = np.floor(poly.min(axis=0) / resolution_m).astype(np.int64)
        hi = np.ceil(poly.max(axis=0) / resolution_m).astype(np.int64)
        ix, iy = np.meshgrid(np.arange(lo[0], hi[0]), np.arange(lo[1], hi[1]), indexing="ij")
        idx = np.stack([ix.ravel(), iy.ravel()], axis=1)
        inside = points_in_convex_polygon((idx + 0.5) * resolution_m, poly)
        keys.append(idx[inside])
    if not keys:
        return np.zeros((0, 2))
    idx = np.concatenate(keys)
    if len(idx) == 0:  # polygons too small to hold a cell centre
        return np.zeros((0, 2))
    # Rows as one integer each (column-major in a box that holds them all): np.unique on a 1-D array, the same
    # lexicographic order as np.unique(axis=0) gives, at a tenth of its cost.
    low = idx.min(axis=0)
    rel = idx - low
    height = int(rel[:, 1].max()) + 1
    flat = np.unique(rel[:, 0] * height + rel[:, 1])
    rows = np.stack([flat // height, flat % height], axis=1) + low
    return (rows + 0.5) * resolution_m
