"""Signed distance to the base of support: hand-computed cases on a rectangle, degenerate hulls,
missing support points, and a brute-force check against scipy's ConvexHull.
"""

import numpy as np
import pytest
from scipy.spatial import ConvexHull

from pi_algorithms.metrics import convex_hull_vertices, scale_polygon, signed_distance_to_hull

# a 0.2 × 0.1 rectangle given with an interior point and a point on an edge
RECT = np.array([[0.0, 0.0], [0.2, 0.0], [0.1, 0.05], [0.2, 0.1], [0.0, 0.1], [0.1, 0.0]])

CASES = [
    # (point, expected signed distance)
    ((0.1, 0.05), 0.05),          # centre: nearest edges are the long ones
    ((0.02, 0.05), 0.02),         # near the left edge
    ((0.15, 0.09), 0.01),         # near the top edge
    ((0.2, 0.05), 0.0),           # on an edge
    ((0.0, 0.0), 0.0),            # at a corner
    ((0.1, -0.03), -0.03),        # outside, in front of an edge
    ((0.23, 0.14), -0.05),        # outside near a vertex: Euclidean distance to the corner (3-4-5)
    ((-0.03, -0.04), -0.05),
    ((0.2 + 1e-4, 0.1 + 1e-4), -np.sqrt(2) * 1e-4),
]


@pytest.mark.parametrize("point, expected", CASES)
def test_rectangle_cases(point, expected):
    d = signed_distance_to_hull(np.array([point]), RECT)
    np.testing.assert_allclose(d, [expected], atol=1e-15)


def test_per_frame_polygons_equal_the_shared_polygon_and_several_queries():
    points = np.array([p for p, _ in CASES])
    expected = np.array([e for _, e in CASES])
    per_frame = np.broadcast_to(RECT, (len(points), *RECT.shape))
    np.testing.assert_allclose(signed_distance_to_hull(points, per_frame), expected, atol=1e-15)
    queries = np.stack([points, points[::-1]], axis=1)  # (N, 2, 2)
    np.testing.assert_allclose(signed_distance_to_hull(queries, per_frame),
                               np.column_stack([expected, expected[::-1]]), atol=1e-15)


def test_degenerate_segment_has_no_inside():
    seg = np.array([[0.0, 0.0], [0.3, 0.0], [0.1, 0.0], [0.3, 0.0]])
    pts = np.array([[0.1, 0.0], [0.15, 0.02], [-0.03, -0.04], [0.34, 0.03]])
    np.testing.assert_allclose(signed_distance_to_hull(pts, seg), [0.0, -0.02, -0.05, -0.05],
                               atol=1e-15)


def test_degenerate_point_and_missing_support_points():
    pts = np.array([[0.03, 0.04], [0.0, 0.0]])
    single = np.array([[0.0, 0.0], [0.0, 0.0], [np.nan, np.nan]])
    np.testing.assert_allclose(signed_distance_to_hull(pts, single), [-0.05, 0.0], atol=1e-15)
    # one foot not in contact (NaN corners): only the other foot's rectangle counts
    feet = np.vstack([RECT[[0, 1, 3, 4]], np.full((4, 2), np.nan)])
    np.testing.assert_allclose(signed_distance_to_hull(np.array([[0.1, 0.05]]), feet), [0.05],
                               atol=1e-15)
    # no support at all, or an undefined query point: NaN
    assert np.isnan(signed_distance_to_hull(np.array([[0.0, 0.0]]), np.full((4, 2), np.nan))).all()
    assert np.isnan(signed_distance_to_hull(np.array([[np.nan, 0.0]]), RECT)).all()
    assert np.isnan(signed_distance_to_hull(np.array([[0.0, 0.0]]), np.zeros((1, 0, 2)))).all()


def test_two_aligned_feet_with_collinear_corners():
    left = np.array([[-0.09, 0.04], [0.12, 0.04], [0.12, 0.18], [-0.09, 0.18]])
    right = left - [0.0, 0.22]
    both = np.vstack([left, right])  # front and back corners collinear, x = 0.12 and -0.09
    pts = np.array([[0.0, 0.0], [0.1, 0.0], [0.15, 0.0], [0.0, 0.2]])
    np.testing.assert_allclose(signed_distance_to_hull(pts, both), [0.09, 0.02, -0.03, -0.02],
                               atol=1e-15)


def brute_force(point, polygon):
    hull = polygon[ConvexHull(polygon).vertices]  # counter-clockwise
    edge = np.roll(hull, -1, axis=0) - hull
    rel = point - hull
    cross = edge[:, 0] * rel[:, 1] - edge[:, 1] * rel[:, 0]
    length = np.linalg.norm(edge, axis=1)
    if np.all(cross >= 0):
        return np.min(cross / length)
    t = np.clip(np.sum(rel * edge, axis=1) / length**2, 0, 1)
    return -np.min(np.linalg.norm(rel - t[:, None] * edge, axis=1))


def test_random_polygons_against_brute_force():
    rng = np.random.default_rng(11)
    polygons = rng.normal(0.0, 0.1, (300, 8, 2))
    points = rng.normal(0.0, 0.12, (300, 2))
    d = signed_distance_to_hull(points, polygons)
    expected = [brute_force(p, poly) for p, poly in zip(points, polygons, strict=True)]
    np.testing.assert_allclose(d, expected, atol=1e-14)
    assert 0.2 < np.mean(d >= 0) < 0.8  # both sides exercised


def test_convex_hull_vertices_ccw_without_interior_or_collinear_points():
    hull = convex_hull_vertices(np.vstack([RECT, [[np.nan, np.nan]]]))
    assert {tuple(v) for v in hull} == {(0.0, 0.0), (0.2, 0.0), (0.2, 0.1), (0.0, 0.1)}
    x, y = hull[:, 0], hull[:, 1]
    assert 0.5 * np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y) == pytest.approx(0.02)
    assert len(convex_hull_vertices(np.array([[0, 0], [1, 1], [2, 2.0]]))) == 2
    assert len(convex_hull_vertices(np.array([[1, 1], [1, 1.0]]))) == 1


def test_scale_polygon_about_centroid_and_given_centre():
    square = np.array([[0.0, 0.0], [0.2, 0.0], [0.2, 0.1], [0.0, 0.1]])
    np.testing.assert_allclose(scale_polygon(square, 0.5),
                               [[0.05, 0.025], [0.15, 0.025], [0.15, 0.075], [0.05, 0.075]])
    np.testing.assert_allclose(scale_polygon(square, [0.5, 1.0], center=[0.0, 0.0]),
                               [[0.0, 0.0], [0.1, 0.0], [0.1, 0.1], [0.0, 0.1]])
    per_frame = scale_polygon(np.stack([square, square + 1.0]), 0.5)
    np.testing.assert_allclose(per_frame[1], scale_polygon(square, 0.5) + 1.0)
