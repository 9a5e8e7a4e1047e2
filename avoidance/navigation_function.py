"""Dipolar navigation functions over line segments (Sec. III.B), evaluated in log space.

    phi = gamma / (gamma^k + H * prod_i beta_i * beta_0)^(1/k)

gamma = |q - q_d|^2 (distance index to the target), H = eps + (J_d^T (q - q_d))^2 with
J_d = [cos psi_d, sin psi_d] (the dipole term that aligns the arrival with psi_d), beta_i the squared
distance to segment i, beta_0 = r_world^2 - |q - c|^2 (the workspace disc, centred on c).

**beta_i is the distance to the segment, not to its line.** The paper writes
beta_i = min{|q - l1|, |det(l2 - l1, l1 - q)| / |l2 - l1|, |q - l2|}^2; the middle term is the distance
to the infinite line, never larger than the end-point terms, so taken literally every segment would be
an endless wall. We use the true distance (projection clamped to the segment), which is what the
paper's Fig. 4 shows.

**Why log space.** With tens of segments, prod beta_i and gamma^k over- or underflow and phi evaluates
to exactly 0 or 1. Write B = H beta_0 prod beta_i and the *log potential*

    v(q) = ln gamma - (1/k) ln B,          so that    ln phi = -softplus(-k v) / k.

ln phi is a strictly increasing function of v: same level sets (the isoclines of Fig. 4) and, since
grad ln phi = sigmoid(-k v) grad v, the gradient of phi points along

    grad v = grad(gamma)/gamma - (1/k) (grad(H)/H + grad(beta_0)/beta_0 + sum_i grad(beta_i)/beta_i),

which is analytic and finite for hundreds of segments (every term is a sum, no product). That is all
the heading law of eq. (2) needs.

Every function takes a ``DipolarField`` and is vectorised over points q (N, 2) and over segments.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from avoidance.geometry import as_points

_min = np.minimum.reduce  # ndarray.min goes through a Python wrapper: 1 us of the rollout's 20 us step


@dataclass(frozen=True, eq=False)
class DipolarField:
    """One dipolar navigation function: target q_d, arrival orientation psi_d, segments, workspace, gain.

    ``eps_m2`` is the paper's epsilon in H (m^2): it keeps H > 0 on the line through q_d perpendicular
    to psi_d. 1 m^2 makes that line a soft barrier about a metre thick, small against the tens of
    metres of a planning horizon, as the paper asks ("a small positive constant").
    """

    target_xy: np.ndarray  # q_d, (2,)
    target_yaw_rad: float  # psi_d, the desired orientation at the target
    seg_a: np.ndarray  # (M, 2) segment start points
    seg_b: np.ndarray  # (M, 2) segment end points
    center_xy: np.ndarray  # centre c of the workspace disc, (2,)
    r_world_m: float  # radius of the workspace disc
    k: float  # the gain of phi (Sec. III.B: chosen from the number of segments in scope)
    eps_m2: float = 1.0
    # Derived once, so the control loop does no per-step set-up.
    _ab: np.ndarray = field(init=False, repr=False)
    _a_c: np.ndarray = field(init=False, repr=False)
    _ab_c: np.ndarray = field(init=False, repr=False)
    _ab_conj: np.ndarray = field(init=False, repr=False)
    _inv_len2: np.ndarray = field(init=False, repr=False)
    _j_d: np.ndarray = field(init=False, repr=False)
    _scalars: tuple[float, ...] = field(init=False, repr=False)  # plain floats for the per-step sums

    def __post_init__(self) -> None:
        q_d = np.asarray(self.target_xy, dtype=float).reshape(2)
        c = np.asarray(self.center_xy, dtype=float).reshape(2)
        a = np.asarray(self.seg_a, dtype=float).reshape(-1, 2)
        b = np.asarray(self.seg_b, dtype=float).reshape(-1, 2)
        if a.shape != b.shape:
            raise ValueError(
                f"seg_a has shape {a.shape} but seg_b has {b.shape}; segments need one start and one end "
                "each: pass two (M, 2) arrays, e.g. from avoidance.geometry.polygons_edges"
            )
        if not (self.k > 0.0 and math.isfinite(self.k)):
            raise ValueError(f"k={self.k!r} must be a finite positive gain (Sec. III.B), typically 16-256")
        if not self.eps_m2 > 0.0:
            raise ValueError(f"eps_m2={self.eps_m2!r} must be > 0 (it keeps H positive); use e.g. 1.0")
        if not self.r_world_m > 0.0:
            raise ValueError(f"r_world_m={self.r_world_m!r} must be > 0: a disc around vehicle and target")
        if np.hypot(*(q_d - c)) >= self.r_world_m:
            raise ValueError(
                f"target {q_d.tolist()} is outside the workspace disc (centre {c.tolist()}, radius "
                f"{self.r_world_m}); phi needs beta_0 > 0 at the target: enlarge r_world_m or move the centre"
            )
        ab = b - a
        object.__setattr__(self, "target_xy", q_d)
        object.__setattr__(self, "center_xy", c)
        object.__setattr__(self, "seg_a", a)
        object.__setattr__(self, "seg_b", b)
        object.__setattr__(self, "_ab", ab)
        object.__setattr__(self, "_a_c", a[:, 0] + 1j * a[:, 1])
        object.__setattr__(self, "_ab_c", ab[:, 0] + 1j * ab[:, 1])
        object.__setattr__(self, "_ab_conj", ab[:, 0] - 1j * ab[:, 1])
        # A zero-length segment is a point obstacle: t is then 0 and beta is the distance to the point.
        object.__setattr__(self, "_inv_len2", 1.0 / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-300))
        object.__setattr__(
            self, "_j_d", np.array([math.cos(self.target_yaw_rad), math.sin(self.target_yaw_rad)])
        )
        # Unboxed once: indexing numpy arrays for six scalars cost a third of a rollout step.
        object.__setattr__(self, "_scalars", (*q_d.tolist(), *self._j_d.tolist(), *c.tolist(),
                                              float(self.r_world_m**2), 1.0 / self.k, float(self.eps_m2)))

    @property
    def n_segments(self) -> int:
        return len(self.seg_a)


def _segment_offsets(fld: DipolarField, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """e = q - (closest point of each segment), beta = |e|^2, and whether that point is an end: (N, M)."""
    ap = q[:, None, :] - fld.seg_a[None, :, :]
    t_raw = (ap[..., 0] * fld._ab[:, 0] + ap[..., 1] * fld._ab[:, 1]) * fld._inv_len2
    t = np.clip(t_raw, 0.0, 1.0)
    e = ap - t[..., None] * fld._ab
    beta = e[..., 0] ** 2 + e[..., 1] ** 2
    return e, beta, t != t_raw


def _log_terms(fld: DipolarField, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """ln gamma and ln B = ln H + ln beta_0 + sum ln beta_i, each (N,)."""
    r = q - fld.target_xy
    gamma = r[:, 0] ** 2 + r[:, 1] ** 2
    s = r @ fld._j_d
    w = q - fld.center_xy
    beta_0 = fld.r_world_m**2 - (w[:, 0] ** 2 + w[:, 1] ** 2)
    _, beta, _ = _segment_offsets(fld, q)
    with np.errstate(divide="ignore", invalid="ignore"):
        ln_b = np.log(fld.eps_m2 + s**2) + np.log(beta_0) + np.log(beta).sum(axis=1)
        return np.log(gamma), ln_b


def log_potential(fld: DipolarField, points: np.ndarray) -> np.ndarray:
    """v = ln gamma - (1/k) ln(H beta_0 prod beta_i), shape (N,): never under- or overflows.

    ln phi = -softplus(-k v) / k is strictly increasing in v, so v has phi's isoclines and gradient
    direction; use it for pictures when ln phi itself rounds to 0 (far from the target, many segments).
    -inf at the target, +inf on a segment, NaN outside the workspace disc.
    """
    ln_gamma, ln_b = _log_terms(fld, as_points(points))
    with np.errstate(invalid="ignore"):
        return ln_gamma - ln_b / fld.k


def _log_potential_at(fld: DipolarField, x_m: float, y_m: float, beta: np.ndarray | None = None) -> float:
    """``log_potential`` at one point with the 1-D complex sums of ``_heading_rate_beta`` (rollouts).

    ``beta``: the squared segment distances at this point if already known (``_heading_terms`` computes
    the very same array), which saves the rollout its second pass over the segments.
    """
    tx, ty, jx, jy, cx, cy, r2, _, _ = fld._scalars
    rx, ry = x_m - tx, y_m - ty
    s = rx * jx + ry * jy
    wx, wy = x_m - cx, y_m - cy
    beta_0 = r2 - (wx * wx + wy * wy)
    if beta is None:
        ap = complex(x_m, y_m) - fld._a_c
        t = np.minimum(np.maximum((ap * fld._ab_conj).real * fld._inv_len2, 0.0), 1.0)
        e = ap - t * fld._ab_c
        beta = e.real * e.real + e.imag * e.imag
    if len(beta) and _min(beta) > 0.0:  # the rollout's case; errstate alone would cost 2 us
        ln_beta = float(np.add.reduce(np.log(beta)))
    else:
        with np.errstate(divide="ignore", invalid="ignore"):
            ln_beta = float(np.add.reduce(np.log(beta)))
    ln_b = math.log(fld.eps_m2 + s * s) + (math.log(beta_0) if beta_0 > 0.0 else math.nan) + ln_beta
    gamma = rx * rx + ry * ry
    return (math.log(gamma) if gamma > 0.0 else -math.inf) - ln_b / fld.k


def ln_phi(fld: DipolarField, points: np.ndarray) -> np.ndarray:
    """ln phi at each point, shape (N,), computed as -softplus(ln B - k ln gamma) / k.

    0 (phi = 1) on every segment and on the workspace circle, -inf (phi = 0) at the target, in
    (-inf, 0) in between; NaN outside the workspace, where beta_0 < 0 and phi is undefined.
    """
    ln_gamma, ln_b = _log_terms(fld, as_points(points))
    with np.errstate(invalid="ignore", over="ignore"):
        x = ln_b - fld.k * ln_gamma  # ln(B / gamma^k); +inf at the target, -inf on a boundary
        softplus = np.maximum(x, 0.0) + np.log1p(np.exp(-np.abs(x)))
        return np.where(np.isneginf(x), 0.0, -softplus / fld.k)


def grad_direction(fld: DipolarField, points: np.ndarray) -> np.ndarray:
    """grad v, shape (N, 2): parallel to grad phi with a positive factor (see the module docstring).

    Analytic and finite away from the target and the segments, whatever the number of segments.
    """
    return _direction_and_jacobian(fld, as_points(points), jacobian=False)[0]


def _direction_and_jacobian(
    fld: DipolarField, q: np.ndarray, jacobian: bool
) -> tuple[np.ndarray, np.ndarray | None, np.ndarray]:
    """grad v (N, 2), its Jacobian if asked (the Hessian of v, (N, 2, 2)), and min_i beta_i (N,).

    The last is free here and lets a rollout watch its clearance without a second distance pass.
    """
    inv_k = 1.0 / fld.k
    r = q - fld.target_xy
    gamma = r[:, 0] ** 2 + r[:, 1] ** 2
    s = r @ fld._j_d
    h = fld.eps_m2 + s**2
    w = q - fld.center_xy
    beta_0 = fld.r_world_m**2 - (w[:, 0] ** 2 + w[:, 1] ** 2)
    e, beta, at_end = _segment_offsets(fld, q)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv_beta = 1.0 / beta
        d = (
            2.0 * r / gamma[:, None]
            - inv_k * (2.0 * s / h)[:, None] * fld._j_d
            + inv_k * 2.0 * w / beta_0[:, None]
            - inv_k * 2.0 * np.einsum("nm,nmi->ni", inv_beta, e)
        )
        beta_min = beta.min(axis=1) if fld.n_segments else np.full(len(q), np.inf)
        if not jacobian:
            return d, None, beta_min
        eye = np.eye(2)
        rr = r[:, :, None] * r[:, None, :]
        ww = w[:, :, None] * w[:, None, :]
        jac = 2.0 * eye / gamma[:, None, None] - 4.0 * rr / (gamma**2)[:, None, None]
        jac -= inv_k * (2.0 * (fld.eps_m2 - s**2) / h**2)[:, None, None] * np.outer(fld._j_d, fld._j_d)
        jac += inv_k * (2.0 * eye / beta_0[:, None, None] + 4.0 * ww / (beta_0**2)[:, None, None])
        # Segment i: 2 I [end] / beta - (2 + 2 [end]) e e^T / beta^2 (the interior case has no I term:
        # there grad ln beta_i = 2 n / (n . (q - a)) only varies along the normal n).
        end = at_end.astype(float)
        ee = np.einsum("nm,nmi,nmj->nij", (2.0 + 2.0 * end) * inv_beta**2, e, e)
        jac -= inv_k * (2.0 * (end * inv_beta).sum(axis=1)[:, None, None] * eye - ee)
        return d, jac, beta_min


def heading(fld: DipolarField, points: np.ndarray) -> np.ndarray:
    """psi_h of eq. (2), shape (N,): atan2(sign(s) phi_y, sign(s) phi_x), psi_d at the target.

    s = J_d^T (q - q_d) and sgn(0) = +1 as in the paper. For s < 0 (the vehicle behind the target with
    respect to psi_d) psi_h points down the gradient. For s >= 0 it points *up* the gradient: the
    paper's vehicle then reverses onto the target, but a forward-only vehicle would drive away from it.
    The NFC therefore picks psi_d so that s < 0 and ends its rollout when s reaches 0 (see nfc.py).
    """
    q = as_points(points)
    d = grad_direction(fld, q)
    sign = np.where((q - fld.target_xy) @ fld._j_d >= 0.0, 1.0, -1.0)
    psi_h = np.arctan2(sign * d[:, 1], sign * d[:, 0])
    at_target = np.all(q == fld.target_xy, axis=1)
    return np.where(at_target, fld.target_yaw_rad, psi_h)


def heading_and_rate(
    fld: DipolarField, x_m: float, y_m: float, yaw_rad: float, speed_mps: float
) -> tuple[float, float]:
    """psi_h of eq. (2) at one pose and its rate along the motion, dpsi_h/dt = (d x (Hess v . u)) / |d|^2.

    The rate is the feed-forward term of the yaw-rate law; it ignores the jump of pi where s changes sign.
    """
    psi_h, rate, _ = _heading_rate_beta(fld, x_m, y_m, yaw_rad, speed_mps)
    return psi_h, rate


def _heading_rate_beta(
    fld: DipolarField, x_m: float, y_m: float, yaw_rad: float, speed_mps: float
) -> tuple[float, float, float]:
    """psi_h, dpsi_h/dt and min_i beta_i at one point: the control loop's hot path.

    The same sums as ``_direction_and_jacobian`` on 1-D arrays over segments and Python floats for
    the few scalar terms, several times faster for one point than the (N, M, 2) broadcast (a test
    checks both agree).
    """
    return _heading_terms(fld, x_m, y_m, yaw_rad, speed_mps)[:3]


def _heading_terms(
    fld: DipolarField, x_m: float, y_m: float, yaw_rad: float, speed_mps: float
) -> tuple[float, float, float, np.ndarray | None]:
    """``_heading_rate_beta`` plus the beta_i array (None at the target), for ``_log_potential_at``."""
    qx, qy = x_m, y_m
    tx, ty, jx, jy, cx, cy, r2, inv_k, eps = fld._scalars
    rx, ry = qx - tx, qy - ty
    s = rx * jx + ry * jy
    gamma = rx * rx + ry * ry
    if gamma == 0.0:
        beta_at_target = _segment_offsets(fld, np.array([[qx, qy]]))[1]
        return fld.target_yaw_rad, 0.0, float(beta_at_target.min(initial=np.inf)), None
    wx, wy = qx - cx, qy - cy
    beta_0 = r2 - (wx * wx + wy * wy)
    h = eps + s * s
    # Segments as complex numbers (x + iy): half the array operations of separate x and y arrays.
    ap = complex(qx, qy) - fld._a_c
    t_raw = (ap * fld._ab_conj).real * fld._inv_len2
    t = np.minimum(np.maximum(t_raw, 0.0), 1.0)
    at_end = t != t_raw
    e = ap - t * fld._ab_c  # q minus the closest point of each segment
    beta = e.real * e.real + e.imag * e.imag
    beta_min = float(_min(beta)) if len(beta) else math.inf
    if beta_min == 0.0:  # on a segment: phi = 1 and there is no direction
        return math.nan, math.nan, 0.0, beta
    inv_beta = 1.0 / beta
    c = inv_beta * inv_beta * np.where(at_end, 4.0, 2.0)
    sum_e = complex(inv_beta @ e)
    c_ee = complex(c @ (e * e))  # sum c (ex^2 - ey^2) + 2i sum c ex ey
    c_beta = float(c @ beta)
    n_end = float(inv_beta @ at_end)
    sum_ex, sum_ey = sum_e.real, sum_e.imag
    cxx, cyy, cxy = 0.5 * (c_beta + c_ee.real), 0.5 * (c_beta - c_ee.real), 0.5 * c_ee.imag
    # grad v, term by term (module docstring).
    a_h = 2.0 * s / h
    dx = 2.0 * rx / gamma - inv_k * (a_h * jx - 2.0 * wx / beta_0 + 2.0 * sum_ex)
    dy = 2.0 * ry / gamma - inv_k * (a_h * jy - 2.0 * wy / beta_0 + 2.0 * sum_ey)
    # Its Jacobian (symmetric): gamma, H, beta_0 and segment terms.
    g2 = 4.0 / (gamma * gamma)
    b_h = 2.0 * (eps - s * s) / (h * h)
    b_0, b_00 = 2.0 / beta_0, 4.0 / (beta_0 * beta_0)
    diag = 2.0 / gamma + inv_k * (b_0 - 2.0 * n_end)
    jxx = diag - g2 * rx * rx - inv_k * (b_h * jx * jx - b_00 * wx * wx - cxx)
    jxy = -g2 * rx * ry - inv_k * (b_h * jx * jy - b_00 * wx * wy - cxy)
    jyy = diag - g2 * ry * ry - inv_k * (b_h * jy * jy - b_00 * wy * wy - cyy)
    vx, vy = speed_mps * math.cos(yaw_rad), speed_mps * math.sin(yaw_rad)
    ddx, ddy = jxx * vx + jxy * vy, jxy * vx + jyy * vy
    norm2 = dx * dx + dy * dy
    rate = (dx * ddy - dy * ddx) / norm2 if norm2 > 0.0 else 0.0
    sign = 1.0 if s >= 0.0 else -1.0
    return math.atan2(sign * dy, sign * dx), float(rate), beta_min, beta


def yaw_rate_command(
    fld: DipolarField,
    x_m: float,
    y_m: float,
    yaw_rad: float,
    speed_mps: float,
    k_psi_per_s: float,
    max_yaw_rate_radps: float,
) -> float:
    """The yaw-rate law of Sec. III.B, w = -k_psi (psi - psi_h) + dpsi_h/dt, clipped to +-w_max.

    The heading error is wrapped to [-pi, pi) so the vehicle turns the short way round.
    """
    psi_h, rate, _, _ = _heading_terms(fld, x_m, y_m, yaw_rad, speed_mps)
    error = (yaw_rad - psi_h + math.pi) % (2.0 * math.pi) - math.pi
    w = -k_psi_per_s * error + rate
    if not math.isfinite(w):  # on a segment: no direction; the rollout's clearance check stops there
        w = 0.0
    return min(max(w, -max_yaw_rate_radps), max_yaw_rate_radps)


def isoclines(
    fld: DipolarField,
    x_range_m: tuple[float, float],
    y_range_m: tuple[float, float],
    resolution_m: float = 0.5,
    quantity: str = "ln_phi",
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Sample ln phi (or the log potential v, same level sets) on a grid for the Fig. 4 picture.

    Returns xs (nx,), ys (ny,) and the grid (ny, nx), row j at ys[j]; NaN outside the workspace.
    ``quantity="log_potential"`` gives v, which keeps contrast where ln phi rounds to 0 (many segments).
    """
    if quantity not in {"ln_phi", "log_potential"}:
        raise ValueError(f"quantity={quantity!r} is not known; use 'ln_phi' or 'log_potential'")
    if not resolution_m > 0.0:
        raise ValueError(f"resolution_m={resolution_m!r} must be > 0 metres, e.g. 0.5")
    (x0, x1), (y0, y1) = x_range_m, y_range_m
    if not (x1 > x0 and y1 > y0):
        raise ValueError(f"ranges x={x_range_m}, y={y_range_m} must be (low, high) with low < high")
    xs = np.arange(x0, x1 + 0.5 * resolution_m, resolution_m)
    ys = np.arange(y0, y1 + 0.5 * resolution_m, resolution_m)
    gx, gy = np.meshgrid(xs, ys)
    pts = np.stack([gx.ravel(), gy.ravel()], axis=1)
    evaluate = ln_phi if quantity == "ln_phi" else log_potential
    # Chunks bound the (N, M) temporaries for fine grids over many segments.
    chunk = max(1, 200_000 // max(1, fld.n_segments))
    values = np.concatenate([evaluate(fld, pts[i : i + chunk]) for i in range(0, len(pts), chunk)])
    return xs, ys, values.reshape(gy.shape)
