"""Speed of the navigation function's heading (Sec. III.B, eq. (2)) and of an NFC rollout.

    python -m harness.bench heading [--segments 100] [--repeats 7] [--calls 2000]

Prints medians over repeats of: one heading + feed-forward + yaw-rate evaluation at one pose (what a
rollout step costs), the vectorised ``heading`` per point for one point and for a batch of 1000, and a
~100 m rollout past 25 random boxes (100 segments in scope) at the configured step.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from avoidance import navigation_function as nf
from avoidance import nfc
from avoidance.geometry import polygons_edges
from avoidance.interface import VehicleSpec


def _median_us(fn, calls: int, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        times.append((time.perf_counter() - t0) / calls)
    return 1e6 * float(np.median(times))


def _boxes(rng: np.random.Generator, n_boxes: int) -> list[np.ndarray]:
    """Small boxes scattered beside a 100 m route along +x, at least 5 m off it."""
    boxes = []
    while len(boxes) < n_boxes:
        cx, cy = rng.uniform(10.0, 90.0), rng.uniform(-30.0, 30.0)
        if abs(cy) < 8.0:
            continue
        w, h = rng.uniform(1.0, 3.0, 2)
        boxes.append(np.array([[cx - w, cy - h], [cx + w, cy - h], [cx + w, cy + h], [cx - w, cy + h]]))
    return boxes


def main(argv: list[str]) -> int:
    summary = (__doc__ or "").splitlines()[0]
    parser = argparse.ArgumentParser(prog="python -m harness.bench heading", description=summary)
    parser.add_argument("--segments", type=int, default=100, help="segments in scope (multiple of 4)")
    parser.add_argument("--repeats", type=int, default=7, help="repeats; medians are printed")
    parser.add_argument("--calls", type=int, default=2000, help="calls per repeat")
    args = parser.parse_args(argv)
    if args.segments < 4 or args.segments % 4:
        parser.error(f"--segments={args.segments} must be a positive multiple of 4 (boxes have 4 edges)")
    if args.repeats < 1 or args.calls < 1:
        parser.error("--repeats and --calls must be >= 1")
    rng = np.random.default_rng(0)
    boxes = _boxes(rng, args.segments // 4)
    seg_a, seg_b = polygons_edges(boxes)
    goal = np.array([100.0, 0.0])
    fld = nf.DipolarField(goal, 0.0, seg_a, seg_b, np.array([50.0, 0.0]), 80.0, k=2.0 * args.segments)
    x, y, yaw = 20.0, 1.5, 0.1
    config = nfc.NavigationFunctionConfig()
    vehicle = VehicleSpec()
    w_max = vehicle.max_yaw_rate_radps
    one = np.array([[x, y]])
    batch = np.column_stack([rng.uniform(0.0, 100.0, 1000), rng.uniform(-3.0, 3.0, 1000)])

    print(f"{args.segments} segments in scope, k = {fld.k:g}; "
          f"medians of {args.repeats} repeats x {args.calls} calls")
    us = _median_us(lambda: nf.yaw_rate_command(fld, x, y, yaw, 1.0, config.k_psi_per_s, w_max),
                    args.calls, args.repeats)
    print(f"  yaw_rate_command (psi_h, dpsi_h/dt, eq. (2) law), one pose: {us:8.1f} us")
    us = _median_us(lambda: nf.heading(fld, one), args.calls, args.repeats)
    print(f"  heading, vectorised, 1 point:                           {us:8.1f} us")
    calls = max(1, args.calls // 100)
    us = _median_us(lambda: nf.heading(fld, batch), calls, args.repeats) / len(batch)
    print(f"  heading, vectorised, batch of 1000, per point:          {us:8.2f} us")
    roll = nfc.rollout(0.0, 0.0, 0.0, fld, vehicle, config, vehicle.half_width_m)
    ms = _median_us(lambda: nfc.rollout(0.0, 0.0, 0.0, fld, vehicle, config, vehicle.half_width_m),
                    max(1, args.calls // 1000), args.repeats) / 1e3
    length_m = float(np.hypot(*np.diff(roll.xy, axis=0).T).sum())
    print(f"  rollout to the goal ({roll.status}, {length_m:.0f} m, {len(roll.xy) - 1} poses, adaptive steps of "
          f"{config.rollout_dt_s}-{config.rollout_max_dt_s} s): {ms:8.2f} ms")
    if not math.isfinite(ms):
        return 1
    return 0
