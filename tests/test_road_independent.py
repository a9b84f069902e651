"""The analytic road (vehicle.road) against the shapes written out here: a circular arc
through the chord and the rise (round_top), a half-cosine wave, a parabola, linear ramps
(flat_top, step), the lateral band's linear fall-off, the grade plane, a rough section
added on top; and the heightfield patches' elevation encoding as MuJoCo reads it
(hfield_data in [0, 1] scaled by the elevation range above the base).

Tolerances: 1e-12 m (the same formula evaluated in another order) unless said.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from vehicle.road import Feature, HeightfieldPatch, Road, patches
from vehicle.roughness import Roughness

U = np.linspace(-0.5, 5.0, 1101)       # along the feature, from 0.5 m before it


def _arc(u, L, h):
    """A circular arc of chord L and rise |h| (sign of h: hump or dip), 0 off the chord."""
    a = abs(h)
    R = (L * L / 4 + a * a) / (2 * a)
    z = np.sqrt(np.maximum(R * R - (u - L / 2) ** 2, 0.0)) - (R - a)
    return np.where((u >= 0) & (u <= L), math.copysign(1.0, h) * np.maximum(z, 0.0), 0.0)


@pytest.mark.parametrize("L, h", [(3.7, 0.075), (3.7, -0.04), (0.5, 0.1)])
def test_round_top_is_a_circular_arc(L, h):
    """Also a short, steep arc (radius 0.36 m, under 1 m)."""
    f = Feature("round_top", 10.0, L, h)
    assert f.profile(U) == pytest.approx(_arc(U, L, h), abs=1e-12)
    assert f.profile(np.array([L / 2]))[0] == pytest.approx(h, abs=1e-12)
    assert f.x_end == pytest.approx(10.0 + L, abs=1e-12)


def test_sinusoidal_and_parabolic_profiles():
    L, h = 4.0, 0.08
    inside = (U >= 0) & (U <= L)
    s = Feature("sinusoidal", 0.0, L, h).profile(U)
    assert s == pytest.approx(np.where(inside, 0.5 * h * (1 - np.cos(2 * np.pi * U / L)), 0.0),
                              abs=1e-12)
    p = Feature("parabolic", 0.0, L, h).profile(U)
    assert p == pytest.approx(np.where(inside, 4 * h * U / L * (1 - U / L), 0.0), abs=1e-12)
    assert np.max(p) == pytest.approx(h, abs=1e-5)


def test_flat_top_ramps_and_plateau():
    L, h, r = 4.0, 0.1, 0.8
    z = Feature("flat_top", 0.0, L, h, ramp_length=r).profile(U)
    expected = np.where((U >= 0) & (U <= L), h * np.clip(np.minimum(U, L - U) / r, 0, 1), 0.0)
    assert z == pytest.approx(expected, abs=1e-12)
    assert z[np.argmin(np.abs(U - 0.4))] == pytest.approx(0.05, abs=1e-12)   # half-way up


@pytest.mark.parametrize("ramp, used", [(0.3, 0.3), (0.0, 0.002)])
def test_step_ramps_up_and_stays_up(ramp, used):
    """A step of h rises linearly over its ramp (2 mm without one) and stays at h beyond
    its length (it is a change of level, not a bump)."""
    h = 0.05
    z = Feature("step", 0.0, 1.0, h, ramp_length=ramp).profile(U)
    assert z == pytest.approx(np.where(U >= 0, h * np.clip(U / used, 0, 1), 0.0), abs=1e-12)
    assert z[-1] == pytest.approx(h, abs=1e-15)                 # 4 m past its "length"


def test_lateral_band_falls_off_linearly():
    f = Feature("sinusoidal", 0.0, 2.0, 0.05, y_min=-1.0, y_max=0.5, edge_ramp=0.25)
    y = np.linspace(-2.0, 2.0, 401)
    w = np.clip(np.minimum((y + 1.25) / 0.25, (0.75 - y) / 0.25), 0.0, 1.0)
    assert f.lateral(y) == pytest.approx(w, abs=1e-12)
    one_side = Feature("sinusoidal", 0.0, 2.0, 0.05, y_min=0.2, edge_ramp=0.4)
    assert one_side.lateral(y) == pytest.approx(np.clip((y - (0.2 - 0.4)) / 0.4, 0, 1),
                                                abs=1e-12)
    assert Feature("sinusoidal", 0.0, 2.0, 0.05).lateral(y) == pytest.approx(np.ones_like(y))
    x = np.full(y.shape, 1.0)                                   # the crest
    assert f.height_at(x, y) == pytest.approx(0.05 * w, abs=1e-12)


def test_road_height_is_grade_plus_features_plus_roughness():
    hump = Feature("round_top", 20.0, 3.7, 0.075)
    rough = Roughness(road_class="C", seed=3, x_start=40.0, length=30.0)
    road = Road(features=(hump,), grade=0.04, roughness=rough)
    x = np.linspace(0.0, 80.0, 801)
    y = np.linspace(-0.8, 0.8, 801)
    expected = 0.04 * x + _arc(x - 20.0, 3.7, 0.075) + rough.height(x, y)
    assert road.height(x, y) == pytest.approx(expected, abs=1e-12)
    assert np.ptp(rough.height(x, y)) > 1e-3                    # the rough part is there
    # broadcasting: one x against many y
    assert road.height(21.85, y) == pytest.approx(0.04 * 21.85 + 0.075 + rough.height(
        np.full(y.shape, 21.85), y), abs=1e-12)


def test_road_height_broadcasts_without_features():
    """A bare graded plane: z = g x with the broadcast shape of x and y (one x against many
    y, many x against one y, a grid)."""
    road = Road(grade=0.02)
    y = np.linspace(-1.0, 1.0, 5)
    x = np.linspace(0.0, 40.0, 3)
    assert road.height(5.0, y) == pytest.approx(np.full(5, 0.1), abs=1e-15)
    assert road.height(x, 0.0) == pytest.approx(0.02 * x, abs=1e-15)
    assert road.height(x[:, None], y).shape == (3, 5)
    assert road.height(x[:, None], y) == pytest.approx(np.repeat(0.02 * x[:, None], 5, 1))


def test_tile_index_of_a_rough_and_a_smooth_road():
    rough = Roughness(road_class="B", seed=1, x_start=10.0, length=50.0)
    assert Road(roughness=rough).tile_index() == rough.tile_index()
    n, x0, length = Road(roughness=rough).tile_index()
    assert n >= 1 and x0 <= 10.0 and n * length >= 50.0
    assert Road().tile_index()[0] == 0


def test_patches_one_per_feature_then_the_tiles():
    feats = (Feature("round_top", 10.0, 3.7, 0.075), Feature("step", 30.0, 1.0, 0.02))
    rough = Roughness(road_class="C", seed=2, x_start=50.0, length=20.0)
    ps = patches(Road(features=feats, roughness=rough))
    tiles = rough.patches()
    assert len(ps) == 2 + len(tiles)
    for p, f in zip(ps, feats):                  # each covers its feature along x
        assert p.x0 <= f.x_start and p.x0 + 2 * p.rx >= f.x_start + min(f.length, 1.0)
    assert [p.x0 for p in ps[2:]] == [t.x0 for t in tiles]
    assert patches(Road()) == []


def test_patch_elevation_encoding():
    """MuJoCo's hfield: data in [0, 1], height = base + data * elevation range; the patch
    gives z_min (the base) and z_range so that z_min + data * z_range = heights; a flat
    patch keeps a 1 um range (MuJoCo needs a positive one) and data 0."""
    heights = np.array([[0.01, 0.03, 0.02], [0.05, 0.04, 0.01]])
    p = HeightfieldPatch(0.0, -1.0, 1.0, 1.0, heights)
    assert p.z_min == pytest.approx(0.01, abs=1e-15)
    assert p.z_range == pytest.approx(0.04, abs=1e-15)
    data = p.normalized()
    assert data.shape == (6,)
    assert data == pytest.approx(((heights - 0.01) / 0.04).ravel(), abs=1e-12)
    assert p.z_min + data.reshape(2, 3) * p.z_range == pytest.approx(heights, abs=1e-15)
    assert (p.nrow, p.ncol) == (2, 3)
    flat = HeightfieldPatch(0.0, 0.0, 1.0, 1.0, np.full((2, 2), 0.2))
    assert flat.z_range == pytest.approx(1e-6, rel=1e-12)
    assert flat.normalized() == pytest.approx(np.zeros(4), abs=0.0)


def test_patches_follow_the_roads_tolerance():
    """road.tolerance sets the patch's resolution: a 5 mm road takes fewer cells than a
    0.5 mm one, and each patch's bilinear surface stays within its own tolerance."""
    from vehicle.road import bilinear

    f = Feature("round_top", 10.0, 3.7, 0.075)
    x = np.linspace(10.0, 13.7, 2001)
    y = np.linspace(-2.0, 2.0, 2001)
    cells = {}
    for tol in (5e-3, 5e-4):
        (p,) = patches(Road(features=(f,), tolerance=tol))
        xg = np.linspace(p.x0, p.x0 + 2 * p.rx, p.ncol)
        yg = np.linspace(p.y0, p.y0 + 2 * p.ry, p.nrow)
        err = np.abs(bilinear(xg, yg, p.heights, x, y) - f.height_at(x, y))
        assert err.max() <= tol
        cells[tol] = p.nrow * p.ncol
    assert cells[5e-3] < cells[5e-4]
