"""Evidence of free water, so that fusion never turns known-free water into an obstacle (Sec. III.A).

The paper's grid only counts echoes, but every echo also says something HIMM's decrements use: the
nearest return in the cone is at range d, so the water along the beam short of d is free. This keeps
that evidence in a coarse world-fixed grid, beside the vehicle's own track, and answers one question:
does a candidate fused hull cover water known to be free? The mapped obstacles themselves are never
changed by it; only a fusion that would cover such water is refused (``fusion.fuse_into``).

Only echoes count: a ping with no echo is often a dropout (the echo was there and was missed), and a
dropout read as free water marks the unmapped part of a wall free and lets a fusion leave a gap in it
(measured on the wall suite). Multipath readings beyond the true range still pass through obstacles,
so a cell counts as free only with ``min_count`` beams through it and ``hit_ratio`` times more beams than
echoes in it.
"""

from __future__ import annotations

import cv2
import numpy as np

from avoidance.interface import Ping

_ONE = np.int32(1)


class FreeWater:
    """Counts of beams passing through, and of echoes ending in, world cells; the track counts as free."""

    def __init__(self, cell_m: float, cells: int, margin_m: float, min_count: int, hit_ratio: float) -> None:
        self.cell_m = cell_m
        self.cells = cells
        self.margin_m = margin_m
        self.min_count = min_count
        self.hit_ratio = hit_ratio
        self.free = np.zeros((cells, cells), dtype=np.int32)  # [iy, ix]: image layout for cv2
        self.hits = np.zeros((cells, cells), dtype=np.int32)
        self.origin_xy: tuple[float, float] | None = None  # corner of cell [0, 0], set by the first ping
        self._queue: list[tuple[float, float, float, float]] = []

    def _index(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        ix = np.floor((x - self.origin_xy[0]) / self.cell_m).astype(np.int64)
        iy = np.floor((y - self.origin_xy[1]) / self.cell_m).astype(np.int64)
        inside = (ix >= 0) & (ix < self.cells) & (iy >= 0) & (iy < self.cells)
        return ix[inside], iy[inside], inside

    def add_ping(self, ping: Ping, valid: bool) -> None:
        """Queue one beam: free from 1 m out to the echo less the margin; the echo's cell; the sounder's cell.

        Beams are rasterised in one vectorised pass when a question is asked (at most once per mapping
        call), not per ping: the per-ping cost stays a list append.
        """
        if self.origin_xy is None:
            half = 0.5 * self.cells * self.cell_m
            self.origin_xy = (ping.x_m - half, ping.y_m - half)
        self._queue.append((ping.x_m, ping.y_m, ping.bearing_rad, ping.range_m if valid else -1.0))

    def _flush(self) -> None:
        if not self._queue:
            return
        x, y, bearing, rng = np.array(self._queue).T
        self._queue = []
        c, s = np.cos(bearing), np.sin(bearing)
        ox, oy, _ = self._index(x, y)
        # np.add.at takes its fast path (20x) only on a flat array with a value of the array's own dtype.
        np.add.at(self.free.ravel(), oy * self.cells + ox, np.int32(self.min_count))  # the vehicle was here: free
        echo = rng > 0.0
        hx, hy, _ = self._index(x[echo] + rng[echo] * c[echo], y[echo] + rng[echo] * s[echo])
        np.add.at(self.hits.ravel(), hy * self.cells + hx, _ONE)
        reach = np.where(echo, rng - self.margin_m, 0.0)
        step = 0.5 * self.cell_m
        n = np.maximum(np.ceil((reach - 1.0) / step), 0).astype(np.int64)
        if n.sum() == 0:
            return
        beam = np.repeat(np.arange(len(n)), n)
        t = 1.0 + step * (np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n))
        ix, iy, inside = self._index(x[beam] + t * c[beam], y[beam] + t * s[beam])
        flat = iy * self.cells + ix
        # Each cell once per beam. Along a straight beam the cell indices are monotone in x and in y, so a
        # beam never re-enters a cell it left: dropping repeats of the previous sample is np.unique's set.
        keys = beam[inside] * (self.cells * self.cells) + flat
        first = np.ones(len(keys), dtype=bool)
        first[1:] = keys[1:] != keys[:-1]
        np.add.at(self.free.ravel(), flat[first], _ONE)

    def covers(self, polygon: np.ndarray) -> bool:
        """Whether the convex polygon covers a cell of free water (cell centres inside the polygon)."""
        if self.origin_xy is None:
            return False
        self._flush()
        lo = np.floor((np.minimum.reduce(polygon) - self.origin_xy) / self.cell_m).astype(int)
        hi = np.ceil((np.maximum.reduce(polygon) - self.origin_xy) / self.cell_m).astype(int)
        (x0, y0), (x1, y1) = lo.tolist(), hi.tolist()
        x0, y0, x1, y1 = (min(max(v, 0), self.cells) for v in (x0, y0, x1, y1))
        if x1 <= x0 or y1 <= y0:
            return False
        lo = np.array([x0, y0])
        free = self.free[y0:y1, x0:x1]
        hits = self.hits[y0:y1, x0:x1]
        evidence = (free >= self.min_count) & (free >= self.hit_ratio * hits)
        if not evidence.any():
            return False
        mask = np.zeros(free.shape, dtype=np.uint8)
        shift = 4  # sub-cell precision of the rasterised vertices
        # Cell (i, j) spans [i, i + 1) in cell units; cv2 fills pixel centres, so offset by half a cell.
        pts = ((polygon - self.origin_xy) / self.cell_m - lo - 0.5) * (1 << shift)
        cv2.fillConvexPoly(mask, np.round(pts).astype(np.int32), 1, lineType=cv2.LINE_8, shift=shift)
        return bool(np.any(evidence & (mask > 0)))
