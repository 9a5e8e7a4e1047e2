"""Map-quality metrics on hand-built maps with known answers."""

import math

import numpy as np
import pytest

from harness.runs.map_metrics import map_quality


def rect(x0, y0, x1, y1):
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], dtype=float)


def ngon(radius, sides=32):
    a = np.linspace(0, 2 * math.pi, sides, endpoint=False)
    return radius * np.stack([np.cos(a), np.sin(a)], axis=1)


TRUE_SQUARE = rect(0, 0, 2, 2)
BOTTOM_HITS = np.stack([np.linspace(0.01, 1.99, 40), np.zeros(40)], axis=1)


def test_nothing_mapped_is_null():
    q = map_quality([TRUE_SQUARE], [], BOTTOM_HITS)
    assert q == {"map_coverage": None, "map_overapprox": None, "map_phantom_m2": None}


def test_enclosing_square_is_four_times_the_area_with_full_coverage():
    q = map_quality([TRUE_SQUARE], [rect(-1, -1, 3, 3)], BOTTOM_HITS)
    assert q["map_coverage"] == 1.0
    assert q["map_overapprox"] == pytest.approx(4.0, rel=0.01)
    assert q["map_phantom_m2"] == 0.0  # the farthest mapped point is sqrt(2) m from the square


def test_far_square_is_phantom_and_leaves_overapprox_alone():
    q = map_quality([TRUE_SQUARE], [rect(-1, -1, 3, 3), rect(10, 10, 11, 11)], BOTTOM_HITS)
    assert q["map_phantom_m2"] == pytest.approx(1.0, rel=0.01)
    assert q["map_overapprox"] == pytest.approx(4.0, rel=0.01)


def test_half_of_the_hit_edge_covered():
    # Hits span the bottom edge x in [0, 2]; the map covers x in [-0.5, 1]: 4 of the 8 0.25 m pieces.
    q = map_quality([TRUE_SQUARE], [rect(-0.5, -0.5, 1.0, 0.5)], BOTTOM_HITS)
    assert q["map_coverage"] == pytest.approx(0.5)
    # covered true area 1 x 0.5; mapped area within 2 m of the square: all of 1.5 x 1
    assert q["map_overapprox"] == pytest.approx(1.5 / 0.5, rel=0.02)


def test_unhit_boundary_does_not_count():
    # Only the bottom edge was hit: a map covering only the top edge covers none of the hit boundary.
    q = map_quality([TRUE_SQUARE], [rect(-0.5, 1.5, 2.5, 2.5)], BOTTOM_HITS)
    assert q["map_coverage"] == 0.0


@pytest.mark.parametrize(("distance_m", "expected_m2"), [(2.0, 4.0), (4.0, 2.0), (6.0, 0.0)])
def test_phantom_area_beyond_the_documented_distance(distance_m, expected_m2):
    # A strip 3 to 5 m below the square: distance to it is |y|.
    q = map_quality([TRUE_SQUARE], [rect(0, -5, 2, -3)], BOTTOM_HITS, phantom_distance_m=distance_m)
    assert q["map_phantom_m2"] == pytest.approx(expected_m2, abs=0.05)
    assert q["map_overapprox"] is None  # the map covers no true area
    assert q["map_coverage"] == 0.0


def test_cylinder_as_32_gon():
    true = ngon(3.0) + [20.0, 5.0]
    area_32 = 0.5 * 32 * 9.0 * math.sin(2 * math.pi / 32)
    q = map_quality([true], [rect(17, 2, 23, 8)], true[:8])
    assert q["map_overapprox"] == pytest.approx(36.0 / area_32, rel=0.01)
    assert q["map_coverage"] == 1.0
    assert q["map_phantom_m2"] == 0.0


def test_overlapping_mapped_polygons_count_their_union_once():
    q = map_quality([TRUE_SQUARE], [rect(-1, -1, 3, 3), rect(-1, -1, 3, 3)], BOTTOM_HITS)
    assert q["map_overapprox"] == pytest.approx(4.0, rel=0.01)


def test_no_true_obstacles_everything_is_phantom():
    q = map_quality([], [rect(0, 0, 2, 3)], np.zeros((0, 2)))
    assert q["map_phantom_m2"] == pytest.approx(6.0, rel=0.01)
    assert q["map_coverage"] is None and q["map_overapprox"] is None


def test_clockwise_input_is_accepted():
    q = map_quality([TRUE_SQUARE[::-1]], [rect(-1, -1, 3, 3)[::-1]], BOTTOM_HITS)
    assert q["map_overapprox"] == pytest.approx(4.0, rel=0.01)


@pytest.mark.parametrize(
    ("kwargs", "word"),
    [({"phantom_distance_m": -1.0}, "phantom_distance_m"), ({"resolution_m": math.nan}, "resolution_m")],
)
def test_bad_parameters_are_refused(kwargs, word):
    with pytest.raises(ValueError, match=word):
        map_quality([TRUE_SQUARE], [TRUE_SQUARE], BOTTOM_HITS, **kwargs)


def test_degenerate_polygon_is_refused():
    with pytest.raises(ValueError, match="mapped_polygons"):
        map_quality([TRUE_SQUARE], [np.array([[0.0, 0.0], [1.0, 1.0]])], BOTTOM_HITS)


def _areas_measured_everywhere(truth, mapped, distance_m=2.0, resolution_m=0.1):
    """The near and covered cell counts with the exact distance of every cell: what the disc pruning replaces."""
    from avoidance.geometry import convex_hull, point_polygon_distance
    from harness.runs.map_metrics import _union_cells

    cells = _union_cells([convex_hull(m) for m in mapped], resolution_m)
    far, in_truth = np.ones(len(cells), dtype=bool), np.zeros(len(cells), dtype=bool)
    for t in (convex_hull(t) for t in truth):
        dist = point_polygon_distance(cells, t)
        far &= dist > distance_m
        in_truth |= dist == 0.0
    return int((~far).sum()), int(in_truth.sum()), int(far.sum())


def test_pruned_distances_give_the_areas_of_the_exact_pass():
    """The row's map areas skip the exact distance where two discs about each true polygon decide it; on random
    cylinders, boxes and maps around them (cells on and near the 2 m threshold included) the cell counts equal
    those of measuring every cell."""
    rng = np.random.default_rng(7)
    for _ in range(30):
        truth = []
        for _ in range(3):
            centre = rng.uniform(-10, 10, 2)
            if rng.random() < 0.5:
                truth.append(centre + ngon(rng.uniform(0.3, 3.0)))
            else:
                w, h, yaw = rng.uniform(0.2, 6.0), rng.uniform(0.2, 6.0), rng.uniform(0, math.pi)
                rot = np.array([[math.cos(yaw), -math.sin(yaw)], [math.sin(yaw), math.cos(yaw)]])
                truth.append(centre + rect(-w / 2, -h / 2, w / 2, h / 2) @ rot.T)
        mapped = [t + rng.normal(0, 1.5, 2) + rng.normal(0, 0.5, t.shape) for t in truth]
        mapped += [rect(x, y, x + rng.uniform(1, 6), y + rng.uniform(1, 6)) for x, y in rng.uniform(-12, 8, (2, 2))]
        near, covered, far = _areas_measured_everywhere(truth, mapped)
        q = map_quality(truth, mapped, np.zeros((0, 2)))
        assert q["map_phantom_m2"] == pytest.approx(far * 0.01, abs=1e-12)
        if covered:
            assert q["map_overapprox"] == pytest.approx(near / covered, abs=1e-12)
        else:
            assert q["map_overapprox"] is None


def test_union_cells_are_each_cell_once_in_lexicographic_order():
    """The lattice cells of overlapping polygons (negative coordinates included): each once, sorted as
    np.unique(axis=0) sorts them."""
    from avoidance.geometry import convex_hull, points_in_convex_polygon
    from harness.runs.map_metrics import _union_cells

    rng = np.random.default_rng(3)
    polys = [convex_hull(c + rng.normal(0, 2, (6, 2))) for c in rng.uniform(-20, 20, (8, 2))]
    lo = np.floor(np.concatenate(polys).min(axis=0) / 0.1).astype(int) - 1
    hi = np.ceil(np.concatenate(polys).max(axis=0) / 0.1).astype(int) + 1
    ix, iy = np.meshgrid(np.arange(lo[0], hi[0]), np.arange(lo[1], hi[1]), indexing="ij")
    centres = (np.stack([ix.ravel(), iy.ravel()], axis=1) + 0.5) * 0.1
    inside = np.zeros(len(centres), dtype=bool)
    for p in polys:
        inside |= points_in_convex_polygon(centres, p)
    np.testing.assert_array_equal(_union_cells(polys, 0.1), centres[inside])


def test_a_map_too_small_to_hold_a_cell_has_no_area():
    """A mapped sliver holding no lattice cell centre: no phantom area, no covered area (not an error)."""
    sliver = np.array([[0.51, 0.51], [0.54, 0.51], [0.52, 0.53]])  # between the centres 0.45 and 0.55
    q = map_quality([TRUE_SQUARE], [sliver], BOTTOM_HITS)
    assert q["map_phantom_m2"] == 0.0 and q["map_overapprox"] is None
