"""ISO 8608 rough roads (vehicle.roughness): the generated profiles against the standard's
closed-form PSD, the left-right coherence against the isotropic-surface model, the seed,
and the heightfield the tyres read against the analytic surface.

References (independent of the generator):

* ISO 8608:2016 Table 1: Gd(n0) of the classes, written out here in 1e-6 m^3;
* the isotropic coherence gamma(n) = 2^(1-nu)/Gamma(nu) x^nu K_nu(x), checked against a
  direct numerical integration of the isotropic 2-D spectrum (the model's definition);
* the PSD and coherence estimates are Welch estimates over many metres and several seeds;
  their expected scatter (Bendat & Piersol, vehicle.spectral) is computed and required to
  be below a third of the 10 % tolerance, so that the test states a statistical truth.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import integrate

import vehicle.contact as vc
from vehicle import spectral
from vehicle.road import Feature, Road, bilinear
from vehicle.roughness import (ISO8608_GD0, N0, Roughness, displacement_psd, from_dict,
                               isotropic_coherence)
from vehicle.scenario import ScenarioError

TRACK = 1.38684          # m, the sedan's front track
LENGTH = 2000.0          # m per realisation
SEEDS = range(8)         # realisations
DX = 0.05                # m, sampling of the analytic profile (Nyquist 10 cycles/m)
SEGMENT = 200.0          # m, Welch segments (0.005 cycles/m lines)
BANDS = spectral.octave_bands(0.05, 5.0)


def _profiles(road_class="C", waviness=2.0, gd0=None, coherence="isotropic", seeds=SEEDS):
    """Both tracks of each realisation sampled every DX over the full-amplitude part."""
    out = []
    for seed in seeds:
        r = Roughness(road_class=None if gd0 else road_class, gd0=gd0, waviness=waviness,
                      seed=seed, length=LENGTH, track=TRACK, coherence=coherence)
        x = np.arange(r.x_start + r.fade, r.x_end - r.fade, DX)
        out.append((r, r.track_heights(x)))
    return out


def test_class_table_is_iso8608():
    # ISO 8608:2016 Table 1, geometric means of the class limits [1e-6 m^3]
    table = {"A": 16, "B": 64, "C": 256, "D": 1024, "E": 4096, "F": 16384, "G": 65536,
             "H": 262144}
    assert {k: round(v * 1e6) for k, v in ISO8608_GD0.items()} == table
    assert N0 == 0.1
    assert displacement_psd(N0, 256e-6) == pytest.approx(256e-6)
    assert displacement_psd(1.0, 256e-6) == pytest.approx(256e-6 / 100)   # w = 2


@pytest.mark.parametrize("case", [dict(road_class="C"), dict(gd0=100e-6, waviness=2.5)])
def test_psd_per_octave_band(case):
    """Welch PSD of the generated tracks (8 x 2 km) per octave band 0.05 - 5 cycles/m
    against Gd(n0) (n / n0)^-w within 10 %; both tracks."""
    runs = _profiles(**case)
    fs = 1.0 / DX
    nper = int(SEGMENT / DX)
    est = []
    for r, tracks in runs:
        for z in tracks:
            f, g = spectral.psd(z, fs, nper)
            est.append(g)
    g = np.mean(est, axis=0)
    ref = runs[0][0].psd(f)
    n = runs[0][1][0].size
    for band in BANDS:
        ratio = spectral.band_mean(f, g, band) / spectral.band_mean(f, ref, band)
        # expected scatter of the pooled estimate: 1 / sqrt(n_d B_e) over all records
        scatter = spectral.band_psd_scatter(n, nper, fs, band) / math.sqrt(len(est))
        assert scatter < 0.10 / 3, (band, scatter)
        assert abs(ratio - 1) <= 0.10, f"band {band}: estimate / ISO 8608 = {ratio:.3f}"


def test_variance_is_the_integral_of_the_psd():
    # over one full period the series' mean square is sum a^2 / 2 = the integral of Gd
    r = Roughness("B", length=500.0, seed=3)
    x = r.x_start + np.arange(0, 500.0, 0.01)
    zl, zr = r.track_heights(x)
    gd0, n1, n2 = ISO8608_GD0["B"], r.n_min, r.n_max
    closed = gd0 * N0 ** 2 * (1 / n1 - 1 / n2)          # w = 2
    assert np.mean(zl ** 2) == pytest.approx(closed, rel=0.01)
    assert np.mean(zr ** 2) == pytest.approx(closed, rel=0.01)


@pytest.mark.parametrize("w", [2.0, 1.6, 2.5])
def test_isotropic_coherence_is_the_2d_integral(w):
    """gamma(n) against its definition: the cross-spectrum of two lines B apart on a
    surface of 2-D spectrum |kappa|^-(w+1), over the PSD (numerical quadrature)."""
    for n in (0.01, 0.05, 0.1, 0.3, 1.0):
        def s2(m):
            return (n * n + m * m) ** (-(w + 1) / 2)

        cross = 2 * integrate.quad(s2, 0, np.inf, weight="cos", wvar=2 * math.pi * TRACK)[0]
        auto = 2 * integrate.quad(s2, 0, np.inf)[0]
        assert isotropic_coherence(n, TRACK, w) == pytest.approx(cross / auto, abs=1e-6)
    assert isotropic_coherence(0.0, TRACK) == 1.0
    # w = 2: x K1(x); K1(1.2) = 0.4346 (Abramowitz & Stegun Table 9.8)
    assert isotropic_coherence(1.2 / (2 * math.pi * TRACK), TRACK) == pytest.approx(
        1.2 * 0.4346, abs=1e-3)


def test_left_right_coherence_matches_the_isotropic_model():
    runs = _profiles("C")
    fs = 1.0 / DX
    nper = int(SEGMENT / DX)
    gxy, gxx, gyy = [], [], []
    from scipy import signal

    kw = dict(fs=fs, window="hann", nperseg=nper, noverlap=nper // 2)
    for _, (zl, zr) in runs:
        f, a = signal.csd(zl, zr, **kw)
        gxy.append(a)
        gxx.append(signal.welch(zl, **kw)[1])
        gyy.append(signal.welch(zr, **kw)[1])
    gxy, gxx, gyy = (np.mean(v, axis=0) for v in (gxy, gxx, gyy))
    sel = (f >= 0.05) & (f <= 5.0)
    model = isotropic_coherence(f[sel], TRACK)
    real = np.real(gxy[sel]) / np.sqrt(gxx[sel] * gyy[sel])
    msc = np.abs(gxy[sel]) ** 2 / (gxx[sel] * gyy[sel])
    # per spectral line: the coherence function and the magnitude-squared coherence
    assert np.max(np.abs(real - model)) <= 0.1
    assert np.max(np.abs(msc - model ** 2)) <= 0.1
    # and it is not trivially so: the model spans 0.97 down to 0 over the range
    assert model.max() > 0.8 and model.min() < 0.01


def test_same_seed_same_road_other_seed_other_road():
    x = np.linspace(0, 300, 5001)
    y = np.linspace(-0.8, 0.8, 5001)
    a = Roughness("D", seed=11, length=300).height(x, y)
    b = Roughness("D", seed=11, length=300).height(x, y)
    c = Roughness("D", seed=12, length=300).height(x, y)
    assert np.array_equal(a, b)
    assert np.std(a - c) > 0.5 * np.std(a)


def test_fast_evaluation_matches_the_series():
    # the interpolated fine grid against the term-by-term sum, class H (the roughest)
    r = Roughness("H", length=300.0, seed=5)
    rng = np.random.default_rng(0)
    x = rng.uniform(-5, 310, 4000)
    y = rng.uniform(-3, 3, 4000)
    assert np.max(np.abs(r.height(x, y) - r.height_exact(x, y))) < 1e-6


def test_surface_across_the_road():
    r = Roughness("C", length=200.0, track=TRACK, seed=1)
    x = np.linspace(10, 190, 500)
    zl, zr = r.track_heights(x)
    assert np.allclose(r.height(x, TRACK / 2), zl)
    assert np.allclose(r.height(x, -TRACK / 2), zr)
    # a straight crossfall between and to y1 = track/2 + margin, falling to 0 at 3 y1
    y1 = r.y_ruled
    mid = r.height(x, 0.3)
    assert np.allclose(mid, zr + (0.3 + TRACK / 2) / TRACK * (zl - zr))
    assert np.allclose(r.height(x, 2 * y1), 0.5 * r.height(x, y1))
    assert np.allclose(r.height(x, 3 * y1), 0.0)
    # zero outside [x_start, x_end] and faded continuously at both ends
    assert np.all(r.height(np.array([-1.0, 0.0, 200.0, 201.0]), 0.5) == 0.0)
    assert abs(float(r.height(0.01, 0.5))) < 1e-5


# ------------------------------------------------------------- what the tyres read --
@pytest.fixture(scope="module")
def rough_sim(make_sim):
    """A class D section (rough, so that the 1 mm rule binds) with a hump on top of it."""
    rough = Roughness("D", length=240.0, x_start=10.0, track=TRACK, seed=4)
    road = Road(roughness=rough, length=300.0,
                features=(Feature("sinusoidal", 100.0, 3.7, 0.05),))
    return road, make_sim(road)


def test_tyres_read_the_analytic_surface_within_1mm(rough_sim):
    road, sim = rough_sim
    rough = road.roughness
    fw, ro = sim.pipeline.fw, int(sim.pipeline.iw[vc.H_ROAD])
    rng = np.random.default_rng(9)
    n = 6000
    # everywhere on the section (the fades, the tile seams, the lateral fall-off)
    x = np.concatenate([rng.uniform(5.0, 255.0, n),
                        10.0 + rough.tile_index()[2] * rng.integers(1, 3, n // 4)
                        + rng.uniform(-0.05, 0.05, n // 4)])
    y = rng.uniform(-3.2 * rough.y_ruled, 3.2 * rough.y_ruled, x.size)
    h = np.array([vc.road_height(fw, ro, a, b)[0] for a, b in zip(x, y)])
    exact = rough.height_exact(x, y) + sum(f.height_at(x, y) for f in road.features)
    err = np.abs(h - exact)
    k = int(np.argmax(err))
    assert err[k] <= 1e-3, f"{err[k] * 1000:.3f} mm at x = {x[k]:.3f}, y = {y[k]:.3f}"
    # the test has teeth: the section is rough enough that coarser nodes would fail
    assert np.std(rough.height(x, TRACK / 2)) > 0.02


def test_heightfield_tiles_and_their_index(rough_sim):
    road, sim = rough_sim
    rough = road.roughness
    ntile, x0, length = rough.tile_index()
    tiles = rough.patches()
    assert len(tiles) == ntile == int(np.ceil(rough.length / length - 1e-9))
    for k, p in enumerate(tiles):
        assert p.x0 == pytest.approx(x0 + k * length)
        assert p.nrow == 4
    # bilinear on the tile nodes within 1 mm; nodes at most 1 / (8 n_max) apart
    p = tiles[1]
    xg = np.linspace(p.x0, p.x0 + 2 * p.rx, p.ncol)
    yg = np.linspace(p.y0, p.y0 + 2 * p.ry, p.nrow)
    xs = np.random.default_rng(2).uniform(xg[0], xg[-1], 20000)
    ys = np.random.default_rng(3).uniform(-rough.y_ruled, rough.y_ruled, 20000)
    assert np.max(np.abs(bilinear(xg, yg, p.heights, xs, ys) - rough.height(xs, ys))) <= 1e-3
    assert xg[1] - xg[0] <= 1.0 / (8 * rough.n_max) + 1e-12
    # the model holds the tiles once; the kernel finds them from x (tile block of the table)
    iw, fw = sim.pipeline.iw, sim.pipeline.fw
    ro = int(iw[vc.H_ROAD])
    npatch = int(fw[ro + vc.RD_NPATCH])
    rt = ro + 3 + npatch * vc.NRP
    assert int(fw[rt + vc.RT_N]) == ntile and npatch == ntile + 1
    assert int(fw[rt + vc.RT_FIRST]) == 1            # after the hump's patch


# ------------------------------------------------------------------------ bad input --
@pytest.mark.parametrize("table, needle", [
    ({"class": "C", "clas": 1}, "unknown key 'clas'"),
    ({"class": "Q"}, "class"),
    ({"class": 3}, "class"),
    ({}, "give class"),
    ({"class": "C", "gd0": 1e-4}, "either class or gd0"),
    ({"class": "C", "coherence": "isotropc"}, "did you mean 'isotropic'"),
    ({"class": "C", "n_min": 2.0, "n_max": 1.0}, "n_min"),
    ({"class": "C", "seed": -1}, "seed"),
    ({"class": "C", "length": 8.0, "fade": 5.0}, "fade"),
    ({"class": "C", "right_class": "Z"}, "right_class"),
    ({"class": "C", "waviness": 0.0}, "waviness"),
])
def test_bad_roughness_tables_are_refused_naming_the_key(table, needle):
    with pytest.raises(ValueError) as exc:
        from_dict(table, "road.roughness")
    assert needle in str(exc.value) and "road.roughness" in str(exc.value), str(exc.value)


def test_scenario_with_a_bad_roughness_key_names_file_and_key(tmp_path):
    from conftest import assert_scenario_error

    text = """[scenario]
name = "bad"
[road.roughness]
class = "B"
sead = 3
"""
    assert_scenario_error(tmp_path, text, "unknown key 'sead' (did you mean 'seed'?)")


def test_scenario_roughness_round_trip(tmp_path):
    from vehicle.scenario import load_scenario

    p = tmp_path / "ok.toml"
    p.write_text("""[scenario]
name = "ok"
[road]
length = 700.0
[road.roughness]
class = "B"
seed = 3
length = 600.0
right_class = "none"
""")
    sc = load_scenario(p)
    r = sc.road.roughness
    assert (r.road_class, r.seed, r.length, r.right_scale) == ("B", 3, 600.0, 0.0)
    assert isinstance(ScenarioError("x"), ValueError)


def test_the_drawn_road_shows_the_roughness(rough_sim):
    """The drawn copy of each tile (group 2, in the visual variant that render/ draws; the
    fine one is hidden) keeps nodes every few centimetres, so the roughness is seen: its
    heights follow the surface within 1 mm at its own nodes, and its columns are at most
    10 cm apart."""
    import mujoco

    from vehicle import build, names

    road, sim = rough_sim
    m = build.compile_scene(build.build_scene(sim.cars, road, visual=True)[0])
    rough = road.roughness
    k = 1 + 1                                     # the hump is patch 0; the second tile
    g = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, names.ROAD_PATCH_VISUAL.format(index=k))
    assert g >= 0 and m.geom_group[g] == 2
    hf = m.geom_dataid[g]
    nrow, ncol = int(m.hfield_nrow[hf]), int(m.hfield_ncol[hf])
    rx, ry, zr, _ = m.hfield_size[hf]
    assert nrow == 4 and 2 * rx / (ncol - 1) <= 0.10
    z = m.geom_pos[g][2] - 0.002 + zr * m.hfield_data[m.hfield_adr[hf]:m.hfield_adr[hf]
                                                         + nrow * ncol].reshape(nrow, ncol)
    xs = m.geom_pos[g][0] - rx + np.arange(ncol) * 2 * rx / (ncol - 1)
    assert np.max(np.abs(z[2] - rough.height(xs, rough.rows[2]))) < 1e-3
    assert np.std(z[2]) > 0.01                    # visibly rough: centimetres
