import math

import numpy as np
import pytest

from avoidance import navigation_function as nf
from avoidance.geometry import polygons_edges


def box(cx, cy, w, h):
    return np.array([[cx - w / 2, cy - h / 2], [cx + w / 2, cy - h / 2], [cx + w / 2, cy + h / 2],
                     [cx - w / 2, cy + h / 2]], float)


def two_box_field(k=8.0, eps=1.0):
    a, b = polygons_edges([box(11, 0, 2, 10), box(22, 4.5, 4, 3)])
    return nf.DipolarField(np.array([30.0, 0.0]), 0.0, a, b, np.array([15.0, 0.0]), 40.0, k, eps)


def random_segments(rng, n, lo=0.0, hi=100.0):
    a = rng.uniform(lo, hi, (n, 2))
    return a, a + rng.uniform(-4.0, 4.0, (n, 2))


def free_points(fld, rng, n, min_dist=0.5):
    """Random points inside the workspace, away from the segments and the target."""
    pts = []
    while len(pts) < n:
        p = fld.center_xy + rng.uniform(-fld.r_world_m, fld.r_world_m, 2) * 0.9
        _, beta, _ = nf._segment_offsets(fld, p[None])
        inside = np.hypot(*(p - fld.center_xy)) < 0.9 * fld.r_world_m
        if inside and beta.min() > min_dist**2 and np.hypot(*(p - fld.target_xy)) > min_dist:
            pts.append(p)
    return np.array(pts)


def fd_gradient(f, pts, h=1e-6):
    ex, ey = np.array([h, 0.0]), np.array([0.0, h])
    return np.stack([(f(pts + ex) - f(pts - ex)) / (2 * h), (f(pts + ey) - f(pts - ey)) / (2 * h)], axis=-1)


def test_phi_is_zero_at_the_target_and_its_minimum():
    fld = two_box_field()
    assert nf.ln_phi(fld, fld.target_xy)[0] == -np.inf  # phi = 0
    xs, ys, grid = nf.isoclines(fld, (-20.0, 50.0), (-20.0, 20.0), resolution_m=0.5)
    finite = grid[np.isfinite(grid)]
    assert finite.max() <= 0.0  # phi <= 1 everywhere inside
    # The grid minimum is the sample next to the target.
    j, i = np.unravel_index(np.nanargmin(grid), grid.shape)
    assert math.hypot(xs[i] - 30.0, ys[j] - 0.0) <= 0.5


def test_phi_is_one_on_obstacle_boundaries_and_the_workspace_circle():
    fld = two_box_field()
    t = np.linspace(0.0, 1.0, 7)[:, None]
    on_edges = np.concatenate([a + t * (b - a) for a, b in zip(fld.seg_a, fld.seg_b, strict=True)])
    np.testing.assert_array_equal(nf.ln_phi(fld, on_edges), 0.0)
    near_edges = on_edges + 1e-9 * np.array([0.6, 0.8])
    assert np.abs(nf.ln_phi(fld, near_edges)).max() < 1e-6
    # Exactly on the circle (beta_0 = 0 in floating point at the four axis points): phi = 1.
    axis_points = fld.center_xy + fld.r_world_m * np.array([[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]])
    np.testing.assert_array_equal(nf.ln_phi(fld, axis_points), 0.0)
    # And ln phi -> 0 as the circle is approached from inside, at every angle.
    angle = np.linspace(0.0, 2 * np.pi, 50, endpoint=False)
    unit = np.stack([np.cos(angle), np.sin(angle)], axis=1)
    gaps = [1e-1, 1e-4, 1e-7, 1e-10, 1e-13]
    values = [np.abs(nf.ln_phi(fld, fld.center_xy + (fld.r_world_m - g) * unit)) for g in gaps]
    assert np.all(np.diff(values, axis=0) < 0.0)
    assert values[-1].max() < 1e-5
    outside = fld.center_xy + np.array([[fld.r_world_m + 1.0, 0.0]])
    assert np.isnan(nf.ln_phi(fld, outside)).all()


def test_ln_phi_matches_the_direct_formula_where_that_is_representable():
    fld = two_box_field(k=4.0)
    pts = free_points(fld, np.random.default_rng(1), 30)
    r = pts - fld.target_xy
    gamma = (r**2).sum(1)
    h = fld.eps_m2 + (r @ np.array([1.0, 0.0])) ** 2
    beta = nf._segment_offsets(fld, pts)[1].prod(axis=1)
    beta_0 = fld.r_world_m**2 - ((pts - fld.center_xy) ** 2).sum(1)
    phi = gamma / (gamma**fld.k + h * beta * beta_0) ** (1 / fld.k)
    np.testing.assert_allclose(nf.ln_phi(fld, pts), np.log(phi), rtol=1e-10, atol=1e-12)


def test_gradient_direction_is_the_exact_gradient_of_the_log_potential():
    fld = two_box_field(k=16.0)
    pts = free_points(fld, np.random.default_rng(2), 40)
    fd = fd_gradient(lambda p: nf.log_potential(fld, p), pts)
    np.testing.assert_allclose(nf.grad_direction(fld, pts), fd, rtol=1e-5, atol=1e-7)


def test_gradient_direction_agrees_with_finite_differences_of_ln_phi():
    fld = two_box_field(k=4.0)
    pts = free_points(fld, np.random.default_rng(3), 40)
    fd = fd_gradient(lambda p: nf.ln_phi(fld, p), pts)
    d = nf.grad_direction(fld, pts)
    cosine = (fd * d).sum(1) / np.linalg.norm(fd, axis=1) / np.linalg.norm(d, axis=1)
    assert cosine.min() > 1.0 - 1e-6


def test_hessian_matches_finite_differences_of_the_direction():
    rng = np.random.default_rng(4)
    a, b = random_segments(rng, 30, 0.0, 60.0)
    fld = nf.DipolarField(np.array([70.0, 10.0]), 0.4, a, b, np.array([35.0, 5.0]), 80.0, 40.0, 2.0)
    pts = free_points(fld, rng, 25)
    _, jac, _ = nf._direction_and_jacobian(fld, pts, jacobian=True)
    fd = fd_gradient(lambda p: nf.grad_direction(fld, p), pts)  # fd[n, i, j] = d d_i / d x_j
    np.testing.assert_allclose(jac, fd, rtol=1e-4, atol=1e-6 * np.abs(jac).max())


def test_single_point_fast_path_matches_the_vectorised_reference():
    rng = np.random.default_rng(5)
    a, b = random_segments(rng, 100)
    fld = nf.DipolarField(np.array([110.0, -15.0]), -0.13, a, b, np.array([50.0, 0.0]), 120.0, 200.0)
    pts = free_points(fld, rng, 20)
    yaws = rng.uniform(-np.pi, np.pi, len(pts))
    d, jac, beta_min = nf._direction_and_jacobian(fld, pts, jacobian=True)
    psi_ref = nf.heading(fld, pts)
    for p, yaw, dn, jn, bn, psi in zip(pts, yaws, d, jac, beta_min, psi_ref, strict=True):
        v = 0.7 * np.array([math.cos(yaw), math.sin(yaw)])
        dd = jn @ v
        rate_ref = (dn[0] * dd[1] - dn[1] * dd[0]) / (dn @ dn)
        psi_h, rate, beta = nf._heading_rate_beta(fld, p[0], p[1], yaw, 0.7)
        assert psi_h == pytest.approx(psi, abs=1e-12)
        assert rate == pytest.approx(rate_ref, rel=1e-9, abs=1e-12)
        assert beta == pytest.approx(bn, rel=1e-12)


def test_single_point_log_potential_matches_the_vectorised_one():
    """The rollout's progress check samples v through the 1-D path; it must be the same function."""
    rng = np.random.default_rng(6)
    a, b = random_segments(rng, 100)
    fld = nf.DipolarField(np.array([110.0, -15.0]), -0.13, a, b, np.array([50.0, 0.0]), 120.0, 200.0)
    pts = free_points(fld, rng, 50)
    ref = nf.log_potential(fld, pts)
    fast = np.array([nf._log_potential_at(fld, p[0], p[1]) for p in pts])
    np.testing.assert_allclose(fast, ref, rtol=1e-13, atol=1e-12)
    assert nf._log_potential_at(fld, 110.0, -15.0) == -math.inf


def test_heading_rate_is_the_derivative_of_psi_h_along_the_motion():
    fld = two_box_field(k=8.0)
    x, y, yaw, speed, dt = 4.0, -3.0, 0.5, 1.0, 1e-6
    psi_0, rate = nf.heading_and_rate(fld, x, y, yaw, speed)
    x1, y1 = x + speed * dt * math.cos(yaw), y + speed * dt * math.sin(yaw)
    psi_1, _ = nf.heading_and_rate(fld, x1, y1, yaw, speed)
    assert rate == pytest.approx((psi_1 - psi_0) / dt, rel=1e-4)


@pytest.mark.parametrize("where", ["near_goal", "far_from_goal", "near_a_segment"])
def test_heading_is_finite_with_500_segments(where):
    rng = np.random.default_rng(6)
    a, b = random_segments(rng, 500, 0.0, 100.0)
    goal = np.array([110.0, -15.0])
    fld = nf.DipolarField(goal, -0.14, a, b, np.array([50.0, 0.0]), 150.0, 64.0)
    point = {"near_goal": goal + [-0.3, 0.2], "far_from_goal": np.array([-30.0, 40.0]),
             "near_a_segment": a[0] + 1e-3 * (b[0] - a[0]) + [1e-4, 0.0]}[where]
    # The direct formula cannot even be evaluated here: the product of 500 squared distances overflows.
    r = point - goal
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        beta = nf._segment_offsets(fld, point[None])[1]
        direct = (r @ r) / ((r @ r) ** fld.k + np.prod(beta)) ** (1 / fld.k)
    assert not (0.0 < direct < 1.0)
    psi = nf.heading(fld, point)
    psi_h, rate = nf.heading_and_rate(fld, *point, 0.3, 1.0)
    d = nf.grad_direction(fld, point)
    assert np.isfinite(psi).all() and math.isfinite(psi_h) and math.isfinite(rate) and np.isfinite(d).all()
    assert psi_h == pytest.approx(psi[0])
    w = nf.yaw_rate_command(fld, *point, 0.3, 1.0, 1.0, 0.6)
    assert math.isfinite(w) and abs(w) <= 0.6


def test_heading_follows_the_sign_law_of_eq_2():
    fld = two_box_field()
    behind = np.array([[20.0, -8.0], [0.0, 12.0]])  # s < 0: down the gradient
    ahead = np.array([[35.0, 3.0], [32.0, -9.0]])  # s > 0: up the gradient (the reversing vehicle)
    for pts, sign in ((behind, -1.0), (ahead, 1.0)):
        d = nf.grad_direction(fld, pts)
        psi = nf.heading(fld, pts)
        along = np.cos(psi) * d[:, 0] + np.sin(psi) * d[:, 1]
        assert np.all(np.sign(along) == sign)
    assert nf.heading(fld, fld.target_xy)[0] == fld.target_yaw_rad
    assert nf.heading_and_rate(fld, 30.0, 0.0, 1.0, 1.0) == (0.0, 0.0)


def test_far_from_obstacles_the_heading_points_at_the_target():
    # Without segments only gamma, H and beta_0 remain; their pull off the bearing is O(1/k).
    empty = np.zeros((0, 2))
    fld = nf.DipolarField(np.array([50.0, 0.0]), 0.0, empty, empty, np.array([25.0, 0.0]), 1000.0, 200.0)
    psi = nf.heading(fld, np.array([[0.0, 0.0], [10.0, -10.0]]))
    np.testing.assert_allclose(psi, [0.0, math.atan2(10.0, 40.0)], atol=0.01)
    # One small box 40 m off the route bends it away, by about n (2 / (k d)) / (2 / rho) rad.
    a, b = polygons_edges([box(30.0, 40.0, 2.0, 2.0)])
    fld = nf.DipolarField(np.array([50.0, 0.0]), 0.0, a, b, np.array([25.0, 0.0]), 1000.0, 200.0)
    assert -0.03 < nf.heading(fld, np.array([0.0, 0.0]))[0] < -0.005


def test_yaw_rate_law_is_clipped_and_turns_the_short_way():
    fld = nf.DipolarField(np.array([30.0, 0.0]), 0.0, np.zeros((0, 2)), np.zeros((0, 2)),
                          np.array([15.0, 0.0]), 100.0, 16.0)
    # Heading north at (0, -10): the target bearing (0.32 rad) is clockwise, so w < 0, saturated;
    # heading south-west the short way round is anticlockwise.
    assert nf.yaw_rate_command(fld, 0.0, -10.0, math.pi / 2, 1.0, 1.0, 0.6) == -0.6
    assert nf.yaw_rate_command(fld, 0.0, -10.0, -math.pi / 2, 1.0, 1.0, 0.6) == 0.6
    assert nf.yaw_rate_command(fld, 0.0, -10.0, -math.pi / 2, 1.0, 1.0, 0.25) == 0.25
    # On the heading, only the feed-forward dpsi_h/dt remains.
    psi_h, _ = nf.heading_and_rate(fld, 0.0, -10.0, 0.3, 1.0)
    _, rate = nf.heading_and_rate(fld, 0.0, -10.0, psi_h, 1.0)
    assert rate != 0.0
    assert nf.yaw_rate_command(fld, 0.0, -10.0, psi_h, 1.0, 1.0, 0.6) == pytest.approx(rate)


def test_isoclines_grid_shape_and_log_potential_option():
    fld = two_box_field()
    xs, ys, grid = nf.isoclines(fld, (-30.0, 60.0), (-10.0, 10.0), resolution_m=1.0)
    assert grid.shape == (len(ys), len(xs)) == (21, 91)
    assert np.isnan(grid[0, 0])  # (-30, -10) is outside the workspace disc
    _, _, v = nf.isoclines(fld, (-30.0, 60.0), (-10.0, 10.0), resolution_m=1.0, quantity="log_potential")
    inside = np.isfinite(grid) & np.isfinite(v)
    # Same level sets: ln phi is an increasing function of v.
    order = np.argsort(v[inside])
    assert np.all(np.diff(grid[inside][order]) >= -1e-12)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"k": 0.0}, "k=0.0"),
        ({"k": math.inf}, "k=inf"),
        ({"eps_m2": 0.0}, "eps_m2"),
        ({"r_world_m": 5.0}, "outside the workspace"),
        ({"seg_b": np.zeros((3, 2))}, "seg_a has shape"),
    ],
)
def test_field_rejects_bad_parameters(kwargs, match):
    base = dict(target_xy=np.array([30.0, 0.0]), target_yaw_rad=0.0, seg_a=np.zeros((2, 2)),
                seg_b=np.ones((2, 2)), center_xy=np.array([15.0, 0.0]), r_world_m=40.0, k=8.0)
    with pytest.raises(ValueError, match=match):
        nf.DipolarField(**{**base, **kwargs})


def test_isoclines_rejects_bad_arguments():
    fld = two_box_field()
    with pytest.raises(ValueError, match="quantity"):
        nf.isoclines(fld, (0.0, 1.0), (0.0, 1.0), quantity="phi")
    with pytest.raises(ValueError, match="resolution_m"):
        nf.isoclines(fld, (0.0, 1.0), (0.0, 1.0), resolution_m=0.0)
    with pytest.raises(ValueError, match="low < high"):
        nf.isoclines(fld, (1.0, 0.0), (0.0, 1.0))
