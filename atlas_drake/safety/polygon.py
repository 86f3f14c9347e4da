"""The geometry of static stability, in the ground plane: polygons, margins, bands, goals.

Plain Python and numpy (no Drake): the robot is statically stable while the ground
projection of its centre of mass (CoM) lies inside the support polygon (one sole in
single support, the convex hull of both in double support).

Polygons are ``(k, 2)`` arrays of ground-plane (x, y) vertices in the world frame W
[m], counter-clockwise seen from above:

- :func:`sole_polygon` the 4 ground-projected corners of one sole's contact rectangle;
- :func:`support_polygon` the convex hull of several sole polygons;
- :func:`signed_distance` / :func:`nearest_edge_point` the distance of a point to the
  polygon's edge, positive inside, negative outside;
- the **penalty band**: the strip of width ``band_width`` along the *inside* of the
  polygon's edge, ``0 <= signed_distance < band_width``. :func:`in_penalty` is true in
  the band *or beyond the edge* (``signed_distance < band_width``): every CoM position
  the planner must not reach. Its inner boundary is the polygon shrunk by
  ``band_width``; :func:`nearest_band_point` is the point of that boundary nearest to a
  safe CoM and :func:`penalty_direction` the vector to it (zero in penalty);
- the **goal region**: the disc of radius ``goal_tolerance`` around a goal point
  (:func:`goal_point`: the centre of the goal sole, or the midpoint of the two sole
  centres), :func:`in_goal_region`.

Notation (Drake's monogram): W world, S a sole frame (origin So at the centre of the
sole's contact rectangle); ``X_WS`` the pose of S in W (any object with Drake's
``rotation().matrix()`` and ``translation()``), ``p_WCm`` the CoM's position in W.
"""

import numpy as np

from atlas_drake.robot.contact import SOLE

# Polygons here have at most a handful of vertices: plain Python loops over the edges
# are several times faster than numpy's per-call overhead (this runs at 100 Hz).
_CORNERS_S_XY = SOLE.corners_S()[:, :2].copy()  # z = 0 in S


def polygon_area(polygon: np.ndarray) -> float:
    """Signed area of a polygon [m^2]: positive when counter-clockwise."""
    pts = np.asarray(polygon, dtype=float).tolist()
    s = 0.0
    for (x0, y0), (x1, y1) in zip(pts, pts[1:] + pts[:1], strict=True):
        s += x0 * y1 - x1 * y0
    return 0.5 * s


def sole_polygon(X_WS) -> np.ndarray:
    """(4, 2) ground projection of a sole's contact rectangle, counter-clockwise.

    ``X_WS`` is the pose of the sole frame S (origin at the rectangle's centre) in W;
    the corners are ``SOLE.corners_S()`` (heel-right, toe-right, toe-left, heel-left),
    mapped to W and dropped onto the ground (z discarded).
    """
    R = X_WS.rotation().matrix()[:2, :2]
    corners = _CORNERS_S_XY @ R.T + X_WS.translation()[:2]
    # A foot upside down (det < 0 seen from above) would list its corners clockwise.
    return corners if R[0, 0] * R[1, 1] - R[0, 1] * R[1, 0] >= 0.0 else corners[::-1].copy()


def _cross(o, a, b) -> float:
    return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])


def convex_hull(points: np.ndarray) -> np.ndarray:
    """(k, 2) convex hull of (n, 2) points, counter-clockwise (Andrew's monotone chain).

    Starts at the lowest-x (then lowest-y) point. Collinear points on the hull's edges
    are dropped; fewer than 3 distinct points give the distinct points themselves.
    """
    pts = sorted(set(map(tuple, np.asarray(points, dtype=float).tolist())))
    if len(pts) <= 2:
        return np.array(pts, dtype=float).reshape(-1, 2)
    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and _cross(lower[-2], lower[-1], p) <= 0.0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and _cross(upper[-2], upper[-1], p) <= 0.0:
            upper.pop()
        upper.append(p)
    return np.array(lower[:-1] + upper[:-1], dtype=float)


def support_polygon(sole_polygons: list) -> np.ndarray:
    """(k, 2) support polygon: the convex hull of the stance soles' polygons, CCW (one
    sole's polygon is its own hull: ``sole_polygon`` lists it counter-clockwise)."""
    if len(sole_polygons) == 1:
        return np.asarray(sole_polygons[0], dtype=float)
    return convex_hull(np.vstack(sole_polygons))


def nearest(pts: list, px: float, py: float) -> tuple:
    """(signed distance [m], nearest edge point x, y [m]) of (px, py) for a CCW convex
    polygon given as a list of [x, y]; a polygon of fewer than 3 vertices has no inside."""
    best, bx, by = np.inf, px, py
    inside = len(pts) >= 3
    for (ax, ay), (cx, cy) in zip(pts, pts[1:] + pts[:1], strict=True):
        ex, ey = cx - ax, cy - ay
        wx, wy = px - ax, py - ay
        if ex * wy - ey * wx < 0.0:
            inside = False
        ee = ex * ex + ey * ey
        t = 0.0 if ee == 0.0 else min(max((wx * ex + wy * ey) / ee, 0.0), 1.0)
        qx, qy = ax + t * ex, ay + t * ey
        d2 = (px - qx) ** 2 + (py - qy) ** 2
        if d2 < best:
            best, bx, by = d2, qx, qy
    d = float(np.sqrt(best))
    return (d if inside else -d), bx, by


def _point(p) -> tuple:
    return float(p[0]), float(p[1])


def contains(polygon: np.ndarray, p) -> bool:
    """True when p (xy) lies inside or on a counter-clockwise convex polygon (k >= 3)."""
    pts = np.asarray(polygon, dtype=float).tolist()
    if len(pts) < 3:
        return False
    px, py = _point(p)
    for (ax, ay), (cx, cy) in zip(pts, pts[1:] + pts[:1], strict=True):
        if (cx - ax) * (py - ay) - (cy - ay) * (px - ax) < 0.0:
            return False
    return True


def signed_distance(polygon: np.ndarray, p) -> float:
    """Signed distance [m] of the point p (xy) to a CCW convex polygon's edge.

    Positive inside (the distance to the nearest edge), zero on the edge, negative
    outside (minus the distance to the polygon).
    """
    return nearest(np.asarray(polygon, dtype=float).tolist(), *_point(p))[0]


def nearest_edge_point(polygon: np.ndarray, p) -> np.ndarray:
    """(2,) the point of the polygon's edge nearest to p (xy)."""
    _, qx, qy = nearest(np.asarray(polygon, dtype=float).tolist(), *_point(p))
    return np.array([qx, qy])


def distance_along(polygon: np.ndarray, p, u, inset: float = 0.0) -> float:
    """How far [m] a point p may move along the unit vector u before it leaves the
    (convex, counter-clockwise) polygon shrunk by ``inset``: 0 when it is outside
    already, ``inf`` when the ray never leaves it."""
    p, u = np.asarray(p, dtype=float)[:2], np.asarray(u, dtype=float)[:2]
    a = np.asarray(polygon, dtype=float)
    edges = np.roll(a, -1, axis=0) - a
    normals = np.column_stack([edges[:, 1], -edges[:, 0]])  # outward for ccw
    normals /= np.linalg.norm(normals, axis=1)[:, None]
    room = np.einsum("ij,ij->i", normals, a - p) - inset  # >= 0 inside, per edge
    if np.any(room < 0.0):
        return 0.0
    rate = normals @ u
    ahead = rate > 1e-12
    return float(np.min(room[ahead] / rate[ahead])) if np.any(ahead) else float("inf")


def in_penalty(polygon: np.ndarray, p, band_width: float) -> bool:
    """True when p is in the penalty band or beyond the edge: signed distance < band_width."""
    return signed_distance(polygon, p) < band_width


def band_direction(sd: float, qx: float, qy: float, px: float, py: float, band: float):
    """(dx, dy) from p to the nearest band point, given p's signed distance sd and
    nearest edge point q; zero in penalty."""
    if sd < band or sd == 0.0:
        return 0.0, 0.0
    s = (sd - band) / sd
    return s * (qx - px), s * (qy - py)


def nearest_band_point(polygon: np.ndarray, p, band_width: float) -> np.ndarray:
    """(2,) the nearest point of the penalty band to p (xy); p itself when in penalty.

    For p safely inside (signed distance d >= band_width) this is the point of the
    band's inner boundary (the polygon shrunk by band_width) nearest to p: p moved by
    ``d - band_width`` toward its nearest edge point. (For a convex polygon the nearest
    point of the shrunk polygon's boundary lies on the offset line of the nearest edge.)
    """
    px, py = _point(p)
    sd, qx, qy = nearest(np.asarray(polygon, dtype=float).tolist(), px, py)
    dx, dy = band_direction(sd, qx, qy, px, py, band_width)
    return np.array([px + dx, py + dy])


def penalty_direction(polygon: np.ndarray, p, band_width: float) -> np.ndarray:
    """(2,) vector from p to the nearest point of the penalty band [m]; zero in penalty.

    The planner's compass state "direction to the nearest penalty".
    """
    px, py = _point(p)
    sd, qx, qy = nearest(np.asarray(polygon, dtype=float).tolist(), px, py)
    return np.array(band_direction(sd, qx, qy, px, py, band_width))


def goal_point(sole_centres: dict, goal: str) -> np.ndarray:
    """(2,) the CoM goal on the ground: a sole's centre, or the midpoint of both.

    ``sole_centres``: side -> position of So in W (xy or xyz); ``goal``: "left",
    "right" or "both".
    """
    if goal == "both":
        return 0.5 * (np.asarray(sole_centres["left"])[:2] + np.asarray(sole_centres["right"])[:2])
    return np.asarray(sole_centres[goal], dtype=float)[:2].copy()


def in_goal_region(goal: np.ndarray, p, goal_tolerance: float) -> bool:
    """True when p (xy) lies within ``goal_tolerance`` of the goal point (a disc)."""
    d = np.asarray(p, dtype=float)[:2] - np.asarray(goal, dtype=float)[:2]
    return bool(np.hypot(d[0], d[1]) <= goal_tolerance)


def approves(margin: float, predicted_margin: float, band_width: float) -> bool:
    """The veto rule: a proposal is approved when its predicted CoM margin [m] is at
    least ``band_width``, or, to avoid a deadlock once the measured CoM is already in
    the band or beyond (``margin < band_width``), when it moves the CoM inward
    (``predicted_margin > margin``)."""
    return predicted_margin >= band_width or (
        margin < band_width and predicted_margin > margin + 1e-9
    )
