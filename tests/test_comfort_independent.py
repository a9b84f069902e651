"""vehicle/comfort.py against references that are not the module:

* the ISO 2631-1:1997 Annex A transfer functions written out here term by term (complex gain
  and phase, not only the |W| of Table 3 that tests/test_iso2631.py checks), and their
  bilinear transform built here from the s-domain polynomials by scipy.signal;
* exposure values of signals whose r.m.s., VDV and running r.m.s. follow from their
  definition (ISO 2631-1 6.3);
* rotation matrices from scipy.spatial.transform.Rotation, and the seat point's motion from
  MuJoCo's own kinematics (mj_kinematics / mj_objectVelocity) of the recorded states.
"""
from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
from scipy import signal
from scipy.spatial.transform import Rotation

from vehicle import comfort
from vehicle.conventions import GRAVITY


def annex_a(f, kind):
    """ISO 2631-1:1997 Annex A, eqs. A.1-A.4, with p = j 2 pi f (rad/s), for Wk and Wd."""
    if kind == "Wk":
        f1, f2, f3, f4, q4, f5, q5, f6, q6 = 0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91
    else:
        f1, f2, f3, f4, q4 = 0.4, 100.0, 2.0, 2.0, 0.63
    p = 2j * np.pi * np.asarray(f, dtype=float)
    w = {k: 2 * np.pi * v for k, v in dict(f1=f1, f2=f2, f3=f3, f4=f4).items()}
    hh = 1.0 / (1.0 + math.sqrt(2) * w["f1"] / p + (w["f1"] / p) ** 2)
    hl = 1.0 / (1.0 + math.sqrt(2) * p / w["f2"] + (p / w["f2"]) ** 2)
    ht = (1.0 + p / w["f3"]) / (1.0 + p / (q4 * w["f4"]) + (p / w["f4"]) ** 2)
    hs = 1.0
    if kind == "Wk":
        w5, w6 = 2 * np.pi * f5, 2 * np.pi * f6
        hs = ((1.0 + p / (q5 * w5) + (p / w5) ** 2) / (1.0 + p / (q6 * w6) + (p / w6) ** 2)
              * (w5 / w6) ** 2)
    return hh * hl * ht * hs


def annex_a_or_zero(f, kind):
    """annex_a with its limit 0 at f = 0 (the high-pass has a double zero there)."""
    f = np.asarray(f, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(f == 0.0, 0.0, annex_a(np.where(f == 0.0, 1.0, f), kind))


F = np.geomspace(0.05, 240.0, 97)


@pytest.mark.parametrize("kind", ["Wk", "Wd"])
def test_response_is_the_annex_a_product(kind):
    """Complex gain, i.e. magnitude and phase, at 97 frequencies from 0.05 to 240 Hz
    (rel 1e-12: the same products in another order); 'wk', 'k', 'Wd' all name them."""
    np.testing.assert_allclose(comfort.response(F, kind), annex_a(F, kind), rtol=1e-12)
    np.testing.assert_allclose(comfort.response(F, kind.lower()), annex_a(F, kind), rtol=1e-12)
    np.testing.assert_allclose(comfort.response(F, kind[1]), annex_a(F, kind), rtol=1e-12)
    assert comfort.response(3.0, kind).shape == ()
    with pytest.raises(ValueError, match=r"weighting 'Wz': valid are 'Wk' and 'Wd'"):
        comfort.response(F, "Wz")


@pytest.mark.parametrize("kind,fs", [("Wk", 500.0), ("Wk", 1000.0), ("Wd", 500.0),
                                     ("Wk", 200.0), ("Wd", 150.0)])
def test_digital_sos_is_the_prewarped_bilinear_transform(kind, fs):
    """Each Annex A section prewarped (f -> fs/pi tan(pi f / fs)) and transformed by
    scipy.signal.bilinear, built here from the factors of annex_a: the same digital
    frequency response (rel 1e-9); the 100 Hz low-pass is dropped at fs <= 200 Hz only."""
    def warp(f):
        return fs / math.pi * math.tan(math.pi * f / fs)

    q = dict(k=dict(f1=0.4, f2=100.0, f3=12.5, f4=12.5, q4=0.63, f5=2.37, q5=0.91, f6=3.35,
                    q6=0.91),
             d=dict(f1=0.4, f2=100.0, f3=2.0, f4=2.0, q4=0.63))[kind[1].lower()]
    w = {k: 2 * math.pi * warp(v) for k, v in q.items() if k.startswith("f")}
    secs = [([1, 0, 0], [1, math.sqrt(2) * w["f1"], w["f1"] ** 2])]
    if fs > 200.0:
        secs.append(([w["f2"] ** 2], [1, math.sqrt(2) * w["f2"], w["f2"] ** 2]))
    secs.append(([1 / w["f3"], 1], [1 / w["f4"] ** 2, 1 / (q["q4"] * w["f4"]), 1]))
    if "f5" in w:
        secs.append(([1 / w["f5"] ** 2, 1 / (q["q5"] * w["f5"]), 1],
                     [1 / w["f6"] ** 2, 1 / (q["q6"] * w["f6"]), 1]))
        secs[-1] = (np.array(secs[-1][0]) * (w["f5"] / w["f6"]) ** 2, secs[-1][1])
    fd = np.linspace(0.1, 0.45 * fs, 300)
    want = np.ones(fd.size, dtype=complex)
    for num, den in secs:
        b, a = signal.bilinear(num, den, fs)
        want *= signal.freqz(b, a, worN=fd, fs=fs)[1]
    sos = comfort.digital_sos(kind, fs)
    assert sos.shape == (len(secs), 6)
    np.testing.assert_allclose(sos[:, 3], 1.0)                      # normalised a0
    got = signal.sosfreqz(sos, worN=fd, fs=fs)[1]
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-12)
    # prewarping: each section's corner frequency is mapped exactly (the analogue gain at
    # f1 = 0.4 Hz and at f4 is met by the digital filter there within 1e-6 relative only
    # because the sections are prewarped; without it the error at f4 = 12.5 Hz and fs = 200
    # Hz would be (tan(pi f / fs) / (pi f / fs) - 1) ~ 1.3 %)
    for fc in (q["f1"], q["f4"]):
        g_dig = abs(signal.sosfreqz(sos, worN=[fc], fs=fs)[1][0])
        assert g_dig == pytest.approx(abs(np.prod([signal.freqz(*signal.bilinear(n, d, fs),
                                                                worN=[fc], fs=fs)[1][0]
                                                   for n, d in secs])), rel=1e-9)


def test_digital_sos_rates():
    with pytest.raises(ValueError, match=r"fs = 3.2 Hz is far too low for ISO 2631"):
        comfort.digital_sos("Wk", 3.2)
    assert comfort.digital_sos("Wk", 3.3).shape == (3, 6)
    assert comfort.digital_sos("Wk", 200.0).shape == (3, 6)    # 2 f2 (1.0001): no low-pass
    assert comfort.digital_sos("Wk", 200.03).shape == (4, 6)
    assert comfort.digital_sos("Wd", 500.0).shape == (3, 6)


def test_weight_methods_and_errors():
    """The bilinear filter is the causal sosfilt of digital_sos from rest; the FFT method
    the analogue gain and phase applied to the zero-padded spectrum (a sine in steady state
    comes out scaled by |W| and delayed by its phase: rel 2e-3 after 5 s)."""
    fs = 400.0
    t = np.arange(0.0, 12.0, 1 / fs)
    a = np.sin(2 * np.pi * 4.0 * t) + 0.5 * np.sin(2 * np.pi * 9.0 * t + 0.3)
    np.testing.assert_array_equal(comfort.weight(a, fs, "Wk"),
                                  signal.sosfilt(comfort.digital_sos("Wk", fs), a))
    h4, h9 = annex_a([4.0, 9.0], "Wk")
    want = (abs(h4) * np.sin(2 * np.pi * 4.0 * t + np.angle(h4))
            + 0.5 * abs(h9) * np.sin(2 * np.pi * 9.0 * t + 0.3 + np.angle(h9)))
    got = comfort.weight(a, fs, "Wk", method="fft")
    mid = (t > 5.0) & (t < 7.0)            # far from both ends of the finite record
    np.testing.assert_allclose(got[mid], want[mid], atol=2e-3)
    assert got.shape == a.shape
    with pytest.raises(ValueError, match=r"method 'iir': 'bilinear' or 'fft'"):
        comfort.weight(a, fs, "Wk", method="iir")
    # an odd-length record pads to the next power of two >= 2 n and keeps its length
    assert comfort.weight(a[:1001], fs, "Wd", method="fft").shape == (1001,)


def test_rms_vdv_mtvv_by_definition():
    """A burst of amplitude 2 lasting 0.25 s in 4 s of silence, at 100 Hz: rms =
    2 sqrt(0.25 / 4), VDV = (2^4 0.25)^(1/4), MTVV (1 s running r.m.s.) = 2 sqrt(0.25),
    with tau = 0.1 s it is 2; the crest factor is peak / rms."""
    fs = 100.0
    x = np.zeros(400)
    x[150:175] = 2.0
    assert comfort.rms(x) == pytest.approx(2 * math.sqrt(25 / 400), rel=1e-12)
    assert comfort.rms([]) == 0.0
    assert comfort.vdv(x, fs) == pytest.approx((16 * 0.25) ** 0.25, rel=1e-12)
    assert comfort.mtvv(x, fs) == pytest.approx(2 * math.sqrt(0.25), rel=1e-12)
    assert comfort.mtvv(x, fs, tau=0.1) == pytest.approx(2.0, rel=1e-12)
    assert comfort.mtvv(x, fs, tau=0.001) == pytest.approx(2.0, rel=1e-12)   # one sample
    # the burst at the very start: the window is cut at the first sample
    y = np.zeros(400)
    y[:50] = 1.0
    assert comfort.mtvv(y, fs) == pytest.approx(math.sqrt(0.5), rel=1e-12)


def test_evaluate_window_and_exposure():
    """evaluate() weights the whole record, then takes the window: the numbers are those of
    the weighted signal's slice (computed here); zero signal: crest factor nan."""
    fs = 250.0
    t = np.arange(0.0, 10.0, 1 / fs)
    a = np.sin(2 * np.pi * 1.7 * t) * np.exp(-0.1 * t)
    aw = signal.sosfilt(comfort.digital_sos("Wd", fs), a)[500:2000]
    e = comfort.evaluate(a, fs, "Wd", slice(500, 2000))
    r = math.sqrt(np.mean(aw ** 2))
    assert e.a_w == pytest.approx(r, rel=1e-12)
    assert e.peak == pytest.approx(np.abs(aw).max(), rel=1e-12)
    assert e.crest_factor == pytest.approx(np.abs(aw).max() / r, rel=1e-12)
    assert e.vdv == pytest.approx((np.sum(aw ** 4) / fs) ** 0.25, rel=1e-12)
    assert e.duration == 6.0
    d = e.as_dict()
    assert d["a_w"] == e.a_w and set(d) == {"a_w", "peak", "crest_factor", "vdv", "mtvv",
                                            "duration"}
    whole = comfort.evaluate(a, fs, "Wd")
    assert whole.duration == 10.0 and whole.a_w > 0
    z = comfort.evaluate(np.zeros(100), fs, "Wk")
    assert z.a_w == 0.0 and z.peak == 0.0 and math.isnan(z.crest_factor)


def test_quat_to_mat_is_the_rotation_matrix():
    """Random unit quaternions (MuJoCo's w, x, y, z) against scipy's Rotation (x, y, z, w)."""
    rng = np.random.default_rng(4)
    q = rng.normal(size=(50, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    want = Rotation.from_quat(q[:, [1, 2, 3, 0]]).as_matrix()
    np.testing.assert_allclose(comfort.quat_to_mat(q), want, atol=1e-14)


def test_point_kinematics_of_a_spinning_and_translating_body():
    """A body yawing at constant rate W while its origin moves at constant velocity V:
    the point r has velocity V + W x (R r) and acceleration -W^2 (R r)_xy (centripetal),
    exact at every sample; a body-fixed accelerometer reads R^T (a + g z)."""
    t = np.arange(0.0, 2.0, 0.002)
    wz = 1.3
    yaw = wz * t
    pos = np.column_stack([3.0 * t, -1.0 * t, 0.4 + 0 * t])
    vel = np.tile([3.0, -1.0, 0.0], (t.size, 1))
    quat = np.column_stack([np.cos(yaw / 2), 0 * t, 0 * t, np.sin(yaw / 2)])
    omega = np.tile([0.0, 0.0, wz], (t.size, 1))
    r = np.array([0.8, 0.37, -0.1])
    k = comfort.point_kinematics(t, pos, quat, vel, omega, r)
    c, s = np.cos(yaw), np.sin(yaw)
    arm = np.column_stack([c * r[0] - s * r[1], s * r[0] + c * r[1], np.full_like(t, r[2])])
    np.testing.assert_allclose(k["pos"], pos + arm, atol=1e-12)
    np.testing.assert_allclose(k["vel"][:, 0], 3.0 - wz * arm[:, 1], atol=1e-12)
    np.testing.assert_allclose(k["vel"][:, 1], -1.0 + wz * arm[:, 0], atol=1e-12)
    acc = np.column_stack([-wz ** 2 * arm[:, 0], -wz ** 2 * arm[:, 1], 0 * t])
    # central differences of exact velocities: error (wz dt)^2 / 6 ~ 1e-6 of the amplitude
    np.testing.assert_allclose(k["acc"], acc, atol=2e-5)
    body = np.column_stack([c * acc[:, 0] + s * acc[:, 1], -s * acc[:, 0] + c * acc[:, 1],
                            np.full_like(t, GRAVITY)])
    np.testing.assert_allclose(k["acc_body"], body, atol=2e-5)


@pytest.fixture(scope="module")
def turning_run(make_sim):
    from vehicle.drivers import Constant, cruise

    sim = make_sim()
    sim.reset(speeds=12.0)
    drv = cruise(12.0, Constant(0.05))
    res = sim.run(0.3, drv, output_dt=0.002)
    return sim, res


def test_seat_acceleration_follows_mujoco_kinematics(turning_run):
    """The seat point of the default SeatPoint, for the recorded states of a car turning in:
    position and velocity from MuJoCo's own kinematics of each state (mj_kinematics,
    mj_objectVelocity at the chassis), acceleration their central difference (the method
    the module documents), to 1e-9 m and m/s (rounding) and 1e-6 m/s^2."""
    sim, res = turning_run
    kin = comfort.seat_acceleration(res, sim)
    m = sim.model
    d = mujoco.MjData(m)
    chassis = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, next(
        m.body(i).name for i in range(m.nbody) if m.body(i).name.endswith("chassis")))
    params = sim.cars[0].params
    r = np.array([params.a - 1.30, 0.37, -0.10])
    np.testing.assert_allclose(kin["r_body"], r, rtol=0, atol=1e-15)
    pos, vel, rot = [], [], []
    v6 = np.zeros(6)
    for qp, qv in zip(res.states["qpos"], res.states["qvel"]):
        d.qpos[:], d.qvel[:] = qp, qv
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_comVel(m, d)
        R = d.xmat[chassis].reshape(3, 3).copy()
        mujoco.mj_objectVelocity(m, d, mujoco.mjtObj.mjOBJ_BODY, chassis, v6, 0)
        arm = R @ r
        pos.append(d.xpos[chassis] + arm)
        vel.append(v6[3:] + np.cross(v6[:3], arm))
        rot.append(R)
    pos, vel, rot = np.array(pos), np.array(vel), np.array(rot)
    t = res.states["time"]
    np.testing.assert_allclose(kin["pos"], pos, atol=1e-9)
    np.testing.assert_allclose(kin["vel"], vel, atol=1e-9)
    acc = np.gradient(vel, t, axis=0, edge_order=2)
    np.testing.assert_allclose(kin["acc"], acc, atol=1e-6)
    np.testing.assert_allclose(kin["az"], acc[:, 2], atol=1e-6)
    body = np.einsum("nji,nj->ni", rot, acc + [0.0, 0.0, GRAVITY])
    np.testing.assert_allclose(kin["ay_body"], body[:, 1], atol=1e-6)
    assert kin["fs"] == pytest.approx(500.0, rel=1e-9)
    np.testing.assert_array_equal(kin["time"], t)
    assert np.abs(vel[:, 1]).max() > 0.05        # the car did turn: the check is not trivial
    with pytest.raises(ValueError, match="holds no recorded states"):
        comfort.seat_acceleration(type(res)(channels=res.channels, meta={}), sim)
    # another seat: 0.9 m behind the front axle, on the right
    other = comfort.SeatPoint(behind_front_axle=0.9, y=-0.4, z=0.05)
    assert np.allclose(other.body_offset(params), [params.a - 0.9, -0.4, 0.05])
    assert np.allclose(comfort.seat_acceleration(res, sim, 0, other)["r_body"],
                       [params.a - 0.9, -0.4, 0.05])


# ------------------------------------------------------------ edges the mutants showed --
def test_defaults_and_the_fft_method_as_documented():
    """The default weighting is Wk everywhere; the FFT method is the analogue response on
    the spectrum zero-padded to the next power of two at least twice the record (computed
    here with numpy's FFT and annex_a), for Wd too, and evaluate() passes its method on."""
    fs = 200.0
    rng = np.random.default_rng(9)
    for n in (1, 3, 1000, 1024):
        a = rng.normal(size=n)
        nfft = 2 ** math.ceil(math.log2(max(2 * n, 2)))
        f = np.fft.rfftfreq(nfft, 1 / fs)
        for kind in ("Wk", "Wd"):
            want = np.fft.irfft(np.fft.rfft(a, nfft) * annex_a_or_zero(f, kind), nfft)[:n]
            np.testing.assert_allclose(comfort.weight(a, fs, kind, method="fft"), want,
                                       rtol=1e-10, atol=1e-12)
    a = rng.normal(size=2000)
    np.testing.assert_array_equal(comfort.weight(a, fs), comfort.weight(a, fs, "Wk"))
    np.testing.assert_array_equal(comfort.response(F), comfort.response(F, "Wk"))
    assert comfort.evaluate(a, fs) == comfort.evaluate(a, fs, "Wk")
    e = comfort.evaluate(a, fs, "Wd", method="fft")
    assert e.a_w == pytest.approx(comfort.rms(comfort.weight(a, fs, "Wd", "fft")), rel=1e-12)
    assert e.a_w != pytest.approx(comfort.evaluate(a, fs, "Wd").a_w, rel=1e-6)
    # the 100 Hz low-pass is kept from fs > 2 f2 (1 + 1e-4) = 200.02 Hz on
    assert comfort.digital_sos("Wk", 200.02).shape == (3, 6)
    assert comfort.digital_sos("Wk", 200.021).shape == (4, 6)


def test_running_rms_of_single_samples_and_empty_windows():
    """With a window of one sample the MTVV is the largest |a_w|, wherever it is (first,
    middle, last sample); an empty window gives zeros, not an error."""
    fs = 100.0
    for where in (0, 2, 5):
        x = np.zeros(6)
        x[where] = 3.0
        assert comfort.mtvv(x, fs, tau=0.001) == 3.0
    assert comfort.mtvv([], fs) == 0.0
    e = comfort.evaluate(np.sin(np.arange(300) / 10.0), fs, "Wk", slice(5, 5))
    assert (e.a_w, e.peak, e.vdv, e.mtvv, e.duration) == (0.0, 0.0, 0.0, 0.0, 0.0)
    assert math.isnan(e.crest_factor)


def test_one_quaternion_and_the_no_states_message():
    q = np.array([math.cos(0.3), 0.0, math.sin(0.3), 0.0])       # 0.6 rad about y
    np.testing.assert_allclose(comfort.quat_to_mat(q),
                               Rotation.from_rotvec([0.0, 0.6, 0.0]).as_matrix(), atol=1e-15)


def test_seat_acceleration_message(turning_run):
    sim, res = turning_run
    with pytest.raises(ValueError, match=r"^the result holds no recorded states \(run with "
                                         r"record_states=True\)$"):
        comfort.seat_acceleration(type(res)(channels=res.channels, meta={}), sim)
