"""The ``vehicle`` command.

    vehicle info PRESET [--json] [--set PATH=VALUE ...]   derived quantities of a car
    vehicle scenarios                                     shipped scenarios, one line each
    vehicle run SCENARIO --out DIR [--set PATH=VALUE ...] time histories and summary.json
        [--vehicle PRESET]                                another car than the scenario's
    vehicle render RESULT_DIR_OR_SCENARIO -o out.mp4 [--camera chase] [--panel] [--ghost planar]
    vehicle compare SOURCE_A SOURCE_B -o out.mp4 [--labels A,B]  side-by-side video
    vehicle view RESULT_DIR_OR_SCENARIO                   MuJoCo's interactive viewer
    vehicle correlate SCENARIO --out DIR                  MuJoCo car vs planar model report
    vehicle study hump --out DIR                          the speed-hump ride study
    vehicle enveloping --out DIR                          single- vs multi-point contact
    vehicle sweep FILE --out DIR [--mode serial|processes|fleet] [--scheduler ADDR] [--resume]
    vehicle kc [PRESET] --out DIR [--suspension double_wishbone|mcpherson|all]   K&C curves
    vehicle linkage-compare --out DIR                     linkage car vs equivalent car
    vehicle mjcf PRESET -o car.xml                        the composed MJCF of a car scene
    vehicle tyre-curves FILE.tir --out DIR                tyre curves (PNG and CSV)
    vehicle tyre FILE.tir --fz N --alpha RAD --kappa K --gamma RAD [--json] [--stiffness]
    vehicle demo [--out DIR]                              what `make demo` runs

Angles are printed in degrees and speeds in km/h here only; files hold SI units.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path


def _cmd_info(args) -> int:
    from vehicle.derived import derive, summary_lines
    from vehicle.params import load_preset
    from vehicle.stability import for_params

    p = load_preset(args.preset, args.set)
    d = derive(p)
    linkage = _linkage_info(p)
    stab = for_params(p)
    if args.json:
        print(json.dumps({"preset": p.name, **d.as_dict(), "linkage": linkage,
                          "stability": stab.as_dict()}, indent=2,
                         default=lambda v: None if isinstance(v, float) and not math.isfinite(v)
                         else v))
    else:
        print("\n".join(summary_lines(p, d)))
        print(f"  {stab.describe()} (vehicle.stability)")
        mm, dg = 1000.0, 180 / math.pi
        for axle, k in linkage.items():
            print(f"  {axle} linkage {k['hardpoints']} ({k['suspension']}): roll centre "
                  f"{k['roll_centre_height'] * mm:.1f} mm, camber gain "
                  f"{k['camber_gain'] * dg / mm:+.4f} deg/mm, bump steer "
                  f"{k['bump_steer'] * dg / mm:+.5f} deg/mm, compliance understeer "
                  f"{k['compliance_understeer'] * 9.80665 * dg:+.3f} deg/g (vehicle kc)")
    return 0


def _linkage_info(p) -> dict:
    """The K&C design figures of each linkage axle of ``p`` (vehicle.linkage.kc), by axle."""
    from vehicle import names

    out = {}
    for i, axle in enumerate(("front", "rear")):
        if p.axles[i].type in names.LINKAGE_TYPES:
            from vehicle.linkage.car import axle_setup
            from vehicle.tyres import make_tyre

            out[axle] = axle_setup(p, make_tyre(p), i).design
    return out


def _cmd_scenarios(args) -> int:
    from vehicle.scenario import list_scenarios

    rows = list_scenarios()
    width = max(len(n) for n, _, _ in rows)
    for name, desc, _ in rows:
        print(f"{name:<{width}}  {desc}")
    return 0


def run_scenario(scenario: str, out: Path, overrides=None, quiet=False, vehicle=None) -> tuple:
    """Run a scenario and write its folder; returns (result, summary). ``vehicle``: a preset
    name or vehicle file that replaces the scenario's [vehicle] preset."""
    from vehicle import metrics
    from vehicle.results import write_json
    from vehicle.scenario import load_scenario

    from vehicle.simulate import SimulationDiverged

    sc = load_scenario(scenario)
    if vehicle:  # a vehicle file is named relative to the working directory, not the scenario
        path = Path(vehicle)
        sc = sc.with_changes(**{"vehicle.preset": str(path.resolve()) if path.suffix == ".toml"
                                else vehicle})
    t0 = time.perf_counter()
    try:
        result = sc.run(overrides)
    except SimulationDiverged as exc:   # the run up to its last plausible sample, beside
        exc.save(out)
        exc.args = (f"{exc}; that run and diverged.json are in {out}",)
        raise
    wall = time.perf_counter() - t0
    result.save(out)
    summ = metrics.summary(result)
    summ["scenario"] = sc.name
    summ["wall_time_s"] = wall
    write_json(out / "summary.json", summ)
    if not quiet:
        print(f"{sc.name}: {result.meta['duration']:.2f} s simulated in {wall:.2f} s "
              f"(x{result.meta['realtime_factor']:.0f} real time in the loop) -> {out}")
    return result, summ


def _cmd_run(args) -> int:
    run_scenario(args.scenario, Path(args.out), args.set, vehicle=args.vehicle)
    return 0


def _cmd_render(args) -> int:
    from vehicle.render import commands

    return commands.render(args)


def _cmd_compare(args) -> int:
    from vehicle.render import commands

    return commands.compare(args)


def _cmd_view(args) -> int:
    from vehicle.render import commands

    return commands.view(args)


def _cmd_correlate(args) -> int:
    from vehicle.correlation import cross_check, headline

    report = cross_check(args.scenario, Path(args.out), args.set)
    print("\n".join(headline(report)))
    print(f"  report: {Path(args.out) / 'correlation.md'}")
    return 0


def _cmd_sweep(args) -> int:
    from vehicle.sweep import Interrupted, SweepError, run_sweep

    mode = "dask" if args.scheduler else args.mode
    try:
        res = run_sweep(args.file, Path(args.out), mode=mode, workers=args.workers,
                        resume=args.resume, scheduler=args.scheduler,
                        fleet_size=args.fleet_size)
    except SweepError as exc:
        print(f"vehicle sweep: error: {exc}", file=sys.stderr)
        return 2
    except Interrupted as exc:
        print(f"vehicle sweep: {exc}", file=sys.stderr)
        return 130
    print(f"{res['finished']}/{res['cases']} cases finished ({res['failed']} failed) in "
          f"{res['wall_s']:.1f} s -> {args.out}/summary.csv")
    if args.plot:
        from vehicle.sweep_plots import plot_sweep

        for p in plot_sweep(Path(args.out)):
            print(f"  {p}")
    return 0 if res["failed"] == 0 else 1


def _cmd_enveloping(args) -> int:
    from vehicle.enveloping import report

    for p in report(Path(args.out)):
        print(p)
    return 0


def _cmd_mjcf(args) -> int:
    from vehicle.build import CarSpec, build_scene
    from vehicle.params import load_preset
    from vehicle.road import Road
    from vehicle.tyres import make_tyre

    p = load_preset(args.preset, args.set)
    scene, _ = build_scene([CarSpec(p, make_tyre(p))], Road())
    Path(args.output).write_text(scene.to_xml_string())
    print(f"wrote {args.output}")
    return 0


def _load_tyre(path: str):
    from vehicle.tyres.magic_formula import MagicFormulaTyre

    return MagicFormulaTyre.from_file(path)


def _cmd_tyre_curves(args) -> int:
    from vehicle.tyre_curves import write

    tyre = _load_tyre(args.file)
    loads = [float(v) for v in args.loads.split(",")] if args.loads else None
    for p in write(tyre, args.out, loads):
        print(p)
    return 0


def _cmd_tyre(args) -> int:
    import numpy as np

    tyre = _load_tyre(args.file)
    f = np.atleast_2d(tyre.forces(args.fz, args.kappa, args.alpha, args.gamma, args.vx,
                                  args.mu, args.side))[0]
    res = {"fz_N": args.fz, "kappa": args.kappa, "alpha_rad": args.alpha,
           "gamma_rad": args.gamma, "fx_N": f[0], "fy_N": f[1], "mz_Nm": f[2], "my_Nm": f[3]}
    if args.stiffness:
        res["cornering_stiffness_N_per_rad"] = tyre.cornering_stiffness(args.fz, args.side)
        res["slip_stiffness_N"] = tyre.slip_stiffness(args.fz, args.side)
    if hasattr(tyre, "limits_report"):
        res["clipped"] = tyre.limits_report(args.fz, args.kappa, args.alpha, args.gamma)
    if args.json:
        print(json.dumps({k: (float(v) if isinstance(v, (np.floating, float)) else v)
                          for k, v in res.items()}, indent=2, default=str))
    else:
        for k, v in res.items():
            print(f"{k:>32}: {v}")
    return 0


def _cmd_demo(args) -> int:
    out = Path(args.out)
    t0 = time.perf_counter()
    result, summ = run_scenario("hump_round_top_20kmh", out / "hump_round_top_20kmh")
    print(f"  front suspension travel {summ['max_bump_travel_fl_m'] * 1000:.1f} mm bump, "
          f"{summ['max_rebound_travel_fl_m'] * 1000:.1f} mm rebound; peak pitch "
          f"{math.degrees(summ['peak_abs_pitch_rad']):.2f} deg")
    video = out / "hump_round_top_20kmh.mp4"
    try:
        from vehicle.render.video import render

        info = render(result, video, camera="side" if args.side else "chase")
        print(f"  video: {info['path']} ({info['frames']} frames, {info['render_fps']:.0f} "
              "frames/s)")
    except Exception as exc:  # rendering needs EGL or OSMesa; results are on disk anyway
        print(f"  video not rendered ({type(exc).__name__}: {exc}); set MUJOCO_GL=osmesa?")
    from vehicle.correlation import cross_check, headline

    report = cross_check("lane_change_seed_80kmh", out / "correlation_lane_change")
    print("\n".join(headline(report)))
    try:
        from vehicle.render.ghost import planar_ghost
        from vehicle.render.video import render
        from vehicle.results import Result

        lc = Result.load(out / "correlation_lane_change" / "mujoco")
        info = render(lc, out / "lane_change_seed_80kmh.mp4", camera="chase", panel=True,
                      ghost=planar_ghost(lc), ghost_label="planar model")
        print(f"  video: {info['path']} (MuJoCo car, the planar model as a ghost, channel "
              f"plots; {info['frames']} frames)")
    except Exception as exc:  # rendering needs EGL or OSMesa; results are on disk anyway
        print(f"  video not rendered ({type(exc).__name__}: {exc}); set MUJOCO_GL=osmesa?")
    print(f"demo done in {time.perf_counter() - t0:.1f} s; outputs in {out}/:")
    for p in sorted(out.rglob("*")):
        if p.is_file():
            print(f"  {p}")
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="vehicle", description="Vehicle dynamics on MuJoCo.")
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("info", help="derived quantities of a vehicle preset or file")
    p.add_argument("preset")
    p.add_argument("--json", action="store_true")
    p.add_argument("--set", action="append", default=[], metavar="PATH=VALUE")
    p.set_defaults(fn=_cmd_info)
    p = sub.add_parser("scenarios", help="list the shipped scenarios")
    p.set_defaults(fn=_cmd_scenarios)
    p = sub.add_parser("run", help="run a scenario file (or a shipped scenario's name)")
    p.add_argument("scenario")
    p.add_argument("--out", required=True)
    p.add_argument("--set", action="append", default=[], metavar="PATH=VALUE")
    p.add_argument("--vehicle", default=None, metavar="PRESET",
                   help="a preset name or vehicle file instead of the scenario's own")
    p.set_defaults(fn=_cmd_run)
    from vehicle.render import commands as render_commands

    p = sub.add_parser("render", help="render a result folder (or a scenario) to video")
    render_commands.add_render_arguments(p)
    p.set_defaults(fn=_cmd_render)
    p = sub.add_parser("compare", help="side-by-side video of two results (or scenarios)")
    render_commands.add_compare_arguments(p)
    p.set_defaults(fn=_cmd_compare)
    p = sub.add_parser("view", help="replay a result (or scenario) in MuJoCo's viewer")
    render_commands.add_view_arguments(p)
    p.set_defaults(fn=_cmd_view)
    p = sub.add_parser("correlate", help="MuJoCo car against the planar model (report)")
    p.add_argument("scenario")
    p.add_argument("--out", required=True)
    p.add_argument("--set", action="append", default=[], metavar="PATH=VALUE")
    p.set_defaults(fn=_cmd_correlate)
    p = sub.add_parser("sweep", help="run a parameter sweep file")
    p.add_argument("file")
    p.add_argument("--out", required=True)
    p.add_argument("--mode", default="processes", choices=("serial", "processes", "fleet"))
    p.add_argument("--workers", type=int, default=None, help="processes (default: all cores)")
    p.add_argument("--fleet-size", type=int, default=64, help="cars per model in fleet mode")
    p.add_argument("--scheduler", default=None, help="Dask scheduler address (tcp://...)")
    p.add_argument("--resume", action="store_true", help="run only the missing cases")
    p.add_argument("--plot", action="store_true", help="write the sweep's plots")
    p.set_defaults(fn=_cmd_sweep)
    p = sub.add_parser("enveloping", help="single- vs multi-point tyre contact over obstacles")
    p.add_argument("--out", required=True)
    p.set_defaults(fn=_cmd_enveloping)
    p = sub.add_parser("study", help="the shipped studies (hump: the anti-roll bar finding)")
    studies = p.add_subparsers(dest="study", required=True)
    from vehicle.studies import hump_study

    ph = studies.add_parser("hump", help="split and full-width hump, with and without bars")
    hump_study.add_arguments(ph)
    ph.set_defaults(fn=hump_study.main)
    from vehicle.linkage import kc

    p = sub.add_parser("kc", help="kinematics-and-compliance curves of a linkage suspension")
    kc.add_arguments(p)
    p.set_defaults(fn=kc.main)
    from vehicle.linkage import compare as linkage_compare

    p = sub.add_parser("linkage-compare",
                       help="linkage car (front and/or rear linkage) against the equivalent "
                       "car (report)")
    linkage_compare.add_arguments(p)
    p.set_defaults(fn=linkage_compare.main)
    p = sub.add_parser("mjcf", help="write the composed MJCF of a car on a flat road")
    p.add_argument("preset")
    p.add_argument("-o", "--output", required=True)
    p.add_argument("--set", action="append", default=[], metavar="PATH=VALUE")
    p.set_defaults(fn=_cmd_mjcf)
    p = sub.add_parser("tyre-curves", help="plots and CSV of a .tir tyre's curves")
    p.add_argument("file")
    p.add_argument("--out", required=True)
    p.add_argument("--loads", help="comma-separated loads in N (default 0.5, 1, 1.5 FNOMIN)")
    p.set_defaults(fn=_cmd_tyre_curves)
    p = sub.add_parser("tyre", help="forces of a .tir tyre at one operating point")
    p.add_argument("file")
    p.add_argument("--fz", type=float, required=True, help="vertical load [N]")
    p.add_argument("--kappa", type=float, default=0.0, help="slip ratio [-]")
    p.add_argument("--alpha", type=float, default=0.0, help="slip angle [rad], ISO sign")
    p.add_argument("--gamma", type=float, default=0.0, help="inclination [rad], ISO sign")
    p.add_argument("--vx", type=float, default=20.0, help="speed [m/s]")
    p.add_argument("--mu", type=float, default=1.0, help="road friction scale")
    p.add_argument("--side", type=int, default=1, choices=(1, -1), help="+1 left, -1 right")
    p.add_argument("--stiffness", action="store_true", help="also slip stiffnesses at fz")
    p.add_argument("--json", action="store_true")
    p.set_defaults(fn=_cmd_tyre)
    p = sub.add_parser("demo", help="run and render the demo manoeuvre")
    p.add_argument("--out", default="out/demo")
    p.add_argument("--side", action="store_true", help="side camera instead of chase")
    p.set_defaults(fn=_cmd_demo)
    args = ap.parse_args(argv)
    from vehicle.params import ParameterError
    from vehicle.scenario import ScenarioError

    from vehicle.tyres.tir import TirError

    from vehicle.render.video import RenderError

    from vehicle.linkage.hardpoints import HardpointError

    from vehicle.simulate import SimulationDiverged
    from vehicle.stability import UnstableTimestep

    except_types = (ParameterError, ScenarioError, FileNotFoundError, TirError, RenderError,
                    HardpointError, SimulationDiverged, UnstableTimestep)
    try:
        return args.fn(args)
    except except_types as exc:
        print(f"vehicle {args.cmd}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
