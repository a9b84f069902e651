"""Correlating two results channel by channel (the Simulink-vs-ADAMS metrics).

For each common channel the test result is interpolated onto the reference's time base over
their common span, then:

* ``nrmse``: RMS of (test - reference) divided by the reference's peak |value| (a fraction);
* ``peak_ref``, ``peak_test``: the signed values at the largest |value| of each signal;
* ``peak_time_diff``: time of the test's peak minus time of the reference's peak [s]
  (peaks of the same sign as the reference's largest excursion);
* ``r``: Pearson correlation coefficient.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from vehicle.analytic.planar import PlanarModel, simulate_cases
from vehicle.names import STEER_JOINT, full
from vehicle.results import write_json
from vehicle.scenario import load_scenario
from vehicle.tyres import make_tyre


@dataclass(frozen=True)
class ChannelMetrics:
    channel: str
    nrmse: float
    peak_ref: float
    peak_test: float
    peak_time_ref: float
    peak_time_test: float
    peak_time_diff: float
    r: float

    def as_dict(self) -> dict:
        return asdict(self)


def _peak(t: np.ndarray, x: np.ndarray, sign: float) -> tuple[float, float]:
    i = int(np.argmax(sign * x))
    return float(x[i]), float(t[i])


def align(t_ref, x_ref, t_test, x_test):
    """Both signals on the reference's time base, within the common span."""
    t_ref, x_ref = np.asarray(t_ref, float), np.asarray(x_ref, float)
    t_test, x_test = np.asarray(t_test, float), np.asarray(x_test, float)
    lo, hi = max(t_ref[0], t_test[0]), min(t_ref[-1], t_test[-1])
    keep = (t_ref >= lo - 1e-12) & (t_ref <= hi + 1e-12)
    t = t_ref[keep]
    return t, x_ref[keep], np.interp(t, t_test, x_test)


def compare_channel(name: str, t_ref, x_ref, t_test, x_test) -> ChannelMetrics:
    t, a, b = align(t_ref, x_ref, t_test, x_test)
    peak = float(np.max(np.abs(a)))
    nrmse = float(np.sqrt(np.mean((b - a) ** 2)) / peak) if peak > 0 else float("nan")
    sign = 1.0 if np.max(a) >= -np.min(a) else -1.0
    pa, ta = _peak(t, a, sign)
    pb, tb = _peak(t, b, sign)
    r = float(np.corrcoef(a, b)[0, 1]) if np.std(a) > 0 and np.std(b) > 0 else float("nan")
    return ChannelMetrics(name, nrmse, pa, pb, ta, tb, tb - ta, r)


def compare(reference: dict, test: dict, channels=None) -> dict[str, ChannelMetrics]:
    """Metrics for every channel present in both (or the ones named), keyed by channel."""
    names = channels or [c for c in reference if c != "time" and c in test]
    return {c: compare_channel(c, reference["time"], reference[c], test["time"], test[c])
            for c in names}


# ------------------------------------------------------------------------ the cross-check --
FIG_663_CHANNELS = ("steer", "ay", "yaw_rate", "side_slip")
TARGETS = {"yaw_rate": 0.05, "ay": 0.05, "side_slip": 0.10}  # NRMSE targets (issue 4)
PEAK_TIME_TARGET = 0.030  # s
#: the planar configurations the cross-check reports (vehicle.analytic.planar.CONFIGURATIONS)
#: and the one its targets are checked on: the model with what the MuJoCo car has
REPORTED_CONFIGURATIONS = ("seed", "roll_stiffness", "dynamic")
CHECKED_CONFIGURATION = "dynamic"


def actual_steer(result, simulation=None) -> tuple[np.ndarray, str]:
    """The bicycle-equivalent road-wheel angle the MuJoCo car's wheels really had [rad], on
    the result's time base, and where it came from: the ``steer`` channel when the result
    records the command separately (``steer_command``: then ``steer`` is the actual angle),
    else the mean of the two front steer hinges' recorded angles (the result's states; the
    hinge joints' addresses from ``simulation``'s model), else the command."""
    ch = result.channels
    if "steer_command" in ch:
        return np.asarray(ch["steer"], float), "steer channel (actual road-wheel angle)"
    qpos = getattr(result, "states", {}).get("qpos")
    if simulation is not None and qpos is not None and len(qpos) == len(ch["time"]):
        import mujoco

        m = simulation.model
        car = simulation.cars[int(result.meta.get("car_index", 0))].name
        ids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, full(car, c, STEER_JOINT))
               for c in ("fl", "fr")]
        if min(ids) >= 0:
            adr = [int(m.jnt_qposadr[i]) for i in ids]
            return (0.5 * (qpos[:, adr[0]] + qpos[:, adr[1]]),
                    "steer hinges' recorded angles (mean of fl, fr)")
    return np.asarray(ch["steer"], float), "steer command (no actual angle recorded)"


def planar_counterpart(mujoco_result, params, tyre, load_transfer: str = "roll_stiffness",
                       dt: float = 1e-3, roll_centres=(0.0, 0.0),
                       compliance_steer=((0.0, 0.0), (0.0, 0.0)), *,
                       configuration: str | None = None, steer=None, **options) -> dict:
    """The planar model driven like the MuJoCo run: the road-wheel steer (``steer`` on the
    result's time base, default its ``steer`` channel) and the MuJoCo car's CG speed as the
    prescribed speed (the book's v_cog input). The model is ``configuration`` of
    vehicle.analytic.planar.CONFIGURATIONS, or else built from ``load_transfer``,
    ``roll_centres``, ``compliance_steer`` and ``options`` (PlanarModel's keywords)."""
    t = mujoco_result["time"]
    t0 = t[0]
    t_end = round((t[-1] - t0) / dt) * dt
    steer = mujoco_result["steer"] if steer is None else np.asarray(steer, float)
    speed = mujoco_result["vx"]

    def steer_fn(tt):
        return np.interp(np.asarray(tt) + t0, t, steer)

    def speed_fn(tt):
        return np.interp(np.asarray(tt) + t0, t, speed)

    geometry = {"roll_centres": roll_centres, "compliance_steer": compliance_steer}
    if configuration is None:
        model = PlanarModel(params, tyre, load_transfer=load_transfer, **geometry, **options)
    else:
        model = PlanarModel.configured(params, tyre, configuration, **geometry, **options)
    every = max(1, int(round((t[1] - t[0]) / dt)))
    n_steps = int(round(t_end / dt))
    while n_steps % every:
        every -= 1
    res = simulate_cases(model, t_end, dt, steer=steer_fn, speed=speed_fn, mode="prescribed",
                         output_every=every)
    ch = res.case(0)
    ch = {k: np.asarray(v) for k, v in ch.items()}
    ch["time"] = ch["time"] + t0
    return ch


def cross_check(scenario, out=None, overrides=None, changes=None) -> dict:
    """Run a scenario in MuJoCo and the planar model in each of REPORTED_CONFIGURATIONS,
    driven by the car's actual road-wheel angle; metrics, and with ``out`` the report files.
    ``changes`` are scenario keys to change (Scenario.with_changes, e.g.
    ``{"driver.speed_kmh": 100}``). Returns the correlation dict; its "configuration" names
    the one the targets are checked on."""
    sc = load_scenario(scenario) if not hasattr(scenario, "run") else scenario
    if changes:
        sc = sc.with_changes(**changes)
    params = sc.vehicle(overrides)
    tyre = make_tyre(params)
    sim = sc.simulation(overrides, tyre=tyre)
    mj = sc.run(overrides, tyre=tyre, simulation=sim)
    steer, steer_source = actual_steer(mj, sim)
    # the planar model's side-slip is that of G, the ground point below the CG: the MuJoCo
    # car's point on the roll axis (vehicle.results), not its CG's, which swings sideways
    # as the body rolls
    mj_ch = dict(mj.channels)
    mj_ch["side_slip_cg"] = mj_ch["side_slip"]
    mj_ch["side_slip"] = mj_ch["side_slip_ground"]
    mj_ch["steer_actual"] = steer
    report = {"scenario": sc.name, "description": sc.description, "vehicle": params.name,
              "tyre": tyre.name, "configuration": CHECKED_CONFIGURATION,
              "steer_input": steer_source, "configurations": {}, "options": {}}
    planar = {}
    for name in REPORTED_CONFIGURATIONS:
        pl = planar_counterpart(mj, params, tyre, configuration=name, steer=steer)
        planar[name] = pl
        metrics = compare(mj_ch, pl, ["ay", "yaw_rate", "side_slip"])
        entry = {k: v.as_dict() for k, v in metrics.items()}
        entry["side_slip_at_cg"] = compare_channel(
            "side_slip_cg", mj_ch["time"], mj_ch["side_slip_cg"], pl["time"],
            pl["side_slip_cg"]).as_dict()
        report["configurations"][name] = entry
        report["options"][name] = PlanarModel.configured(params, tyre, name).options()
    checked = report["configurations"][CHECKED_CONFIGURATION]
    report["targets"] = {"nrmse": TARGETS, "peak_time_diff_s": PEAK_TIME_TARGET}
    report["side_slip_reference"] = ("MuJoCo side-slip of the body point on the roll axis below "
                                     "the CG (side_slip_ground); side_slip_at_cg compares the "
                                     "CG's own, which swings sideways as the body rolls "
                                     "(the planar model's side_slip_cg: that of G without a "
                                     "roll degree of freedom)")
    report["peak_time_sign"] = "planar minus MuJoCo: positive when the MuJoCo car peaks first"
    report["meets_targets"] = bool(
        all(checked[c]["nrmse"] <= TARGETS[c] for c in TARGETS)
        and all(abs(checked[c]["peak_time_diff"]) <= PEAK_TIME_TARGET
                for c in ("ay", "yaw_rate")))
    report["peak_ay_mujoco"] = float(np.max(np.abs(mj_ch["ay"])))
    report["units"] = correlation_units(["ay", "yaw_rate", "side_slip"])
    if out is not None:
        write_report(report, mj_ch, planar, out)
        mj.save(Path(out) / "mujoco")
    return report


def correlation_units(channels) -> dict:
    """The units of a correlation report's figures: per channel comparison (``nrmse`` and
    ``r`` ratios, the peak times and their difference in s, the peaks in the channel's own
    unit, given under ``peak``), ``targets`` and ``peak_ay_mujoco``."""
    from vehicle.results import UNITS

    return {"nrmse": "1", "r": "1", "peak_time_ref": "s", "peak_time_test": "s",
            "peak_time_diff": "s", "peak_ref": "the channel's (peak)",
            "peak_test": "the channel's (peak)",
            "peak": {c: UNITS[c] for c in channels},
            "targets.nrmse": "1", "targets.peak_time_diff_s": "s", "peak_ay_mujoco": "m/s^2"}


def write_report(report: dict, mj: dict, planar: dict, out) -> None:
    """correlation.json, correlation.md and the Fig. 6.63-like plot into folder ``out``."""
    import math

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "correlation.json", report)
    labels = {"steer": "road-wheel steer [deg]", "ay": "lateral acceleration [m/s^2]",
              "yaw_rate": "yaw rate [deg/s]", "side_slip": "side-slip [deg]"}
    scale = {"steer": 180 / math.pi, "ay": 1.0, "yaw_rate": 180 / math.pi,
             "side_slip": 180 / math.pi}
    styles = {"seed": ("b:", "planar, seed model (no roll, geometric transfer 6.35/6.36)"),
              "roll_stiffness": ("g-.", "planar, roll-stiffness law, quasi-static"),
              "dynamic": ("r--", "planar, roll DOF + tyres in series + relaxation")}
    fig, axes = plt.subplots(2, 2, figsize=(10, 6.5), dpi=100, sharex=True)
    for ax, ch in zip(axes.ravel(), FIG_663_CHANNELS):
        y = mj.get("steer_command", mj["steer"]) if ch == "steer" else mj[ch]
        ax.plot(mj["time"], scale[ch] * y, "k-", lw=1.6,
                label="MuJoCo car, command" if ch == "steer" else "MuJoCo car (\"ADAMS\")")
        if ch == "steer" and "steer_actual" in mj:
            ax.plot(mj["time"], scale[ch] * mj["steer_actual"], "m-", lw=1.0,
                    label="MuJoCo car, actual (drives the planar model)")
        if ch != "steer":
            for name, pl in planar.items():
                style, label = styles.get(name, ("c-", f"planar, {name}"))
                ax.plot(pl["time"], scale[ch] * pl[ch], style, lw=1.2, label=label)
        ax.set_ylabel(labels[ch])
        ax.grid(True, alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("time [s]")
    axes[0, 1].legend(fontsize=7, loc="best")
    axes[0, 0].legend(fontsize=7, loc="best")
    fig.suptitle(f"{report['scenario']}: {report['description']}", fontsize=10)
    fig.tight_layout()
    fig.savefig(out / "fig_6_63_overlay.png")
    plt.close(fig)
    checked = report["configuration"]
    lines = [f"# Correlation: {report['scenario']}", "", report["description"], "",
             f"Vehicle `{report['vehicle']}`, tyre `{report['tyre']}`; reference: the MuJoCo "
             "car; test: the planar four-wheel model (docs/planar_model.md) driven by the "
             f"MuJoCo car's road-wheel angle ({report['steer_input']}) and its CG speed.", "",
             f"Peak lateral acceleration (MuJoCo): {report['peak_ay_mujoco']:.2f} m/s^2. Peak "
             f"time difference: {report['peak_time_sign']}.", "",
             "| configuration | channel | NRMSE | peak MuJoCo | peak planar | "
             "peak time diff [ms] | r |", "|---|---|---|---|---|---|---|"]
    for name, chans in report["configurations"].items():
        for ch, m in chans.items():
            lines.append(f"| {name} | {ch} | {100 * m['nrmse']:.2f} % | {m['peak_ref']:.4g} | "
                         f"{m['peak_test']:.4g} | {1000 * m['peak_time_diff']:+.0f} | "
                         f"{m['r']:.4f} |")
    lines += ["", "Configurations (vehicle.analytic.planar.CONFIGURATIONS):", ""]
    for name, opts in report["options"].items():
        shown = ", ".join(f"{k} = {v}" for k, v in opts.items() if k != "configuration")
        lines.append(f"* `{name}`: {shown}")
    lines += ["", f"Targets, checked on configuration `{checked}`: NRMSE yaw rate and ay <= 5 %, "
              f"side-slip <= 10 %, peak time difference <= 30 ms. Met: "
              f"**{report['meets_targets']}**.", "", "![overlay](fig_6_63_overlay.png)", ""]
    (out / "correlation.md").write_text("\n".join(lines))


def headline(report: dict) -> list[str]:
    """A few lines for the terminal: the checked configuration's numbers against the
    targets, and the seed model's for comparison."""
    name = report["configuration"]
    out = [f"correlation {report['scenario']} (MuJoCo car vs planar model, configuration "
           f"'{name}'; peak ay {report['peak_ay_mujoco']:.2f} m/s^2; steer input: "
           f"{report['steer_input']}):"]
    for ch in ("ay", "yaw_rate", "side_slip"):
        m = report["configurations"][name][ch]
        s = report["configurations"].get("seed", {}).get(ch)
        seed = (f"; seed model {100 * s['nrmse']:.2f} %, {1000 * s['peak_time_diff']:+.0f} ms"
                if s and name != "seed" else "")
        out.append(f"  {ch:<10} NRMSE {100 * m['nrmse']:5.2f} % (target {100 * TARGETS[ch]:.0f} %)"
                   f", peak time diff {1000 * m['peak_time_diff']:+4.0f} ms, r {m['r']:.4f}{seed}")
    out.append(f"  targets met: {report['meets_targets']}")
    return out
