"""The ``vehicle`` command: one table of sub-commands (:data:`COMMANDS`), the options that
several of them take declared once (:data:`OPTIONS`).

    vehicle info PRESET [--json] [--set PATH=VALUE ...]   derived quantities of a car
    vehicle scenarios                                     shipped scenarios, one line each
    vehicle run SCENARIO --out DIR [--set PATH=VALUE ...] time histories and summary.json
        [--vehicle PRESET]                                another car than the scenario's
    vehicle render RESULT_DIR_OR_SCENARIO -o out.mp4 [--camera chase] [--panel] [--ghost planar]
    vehicle compare SOURCE_A SOURCE_B -o out.mp4 [--labels A,B]  side-by-side video
    vehicle view RESULT_DIR_OR_SCENARIO                   MuJoCo's interactive viewer
    vehicle correlate SCENARIO --out DIR [--set ...]      MuJoCo car vs planar model report
    vehicle study hump --out DIR                          the speed-hump ride study
    vehicle study ride --out DIR [--quick]                random roads: FRFs, comfort maps
    vehicle study ride --out DIR [--quick]                random roads: FRFs, comfort maps
    vehicle enveloping --out DIR                          single- vs multi-point contact
    vehicle sweep FILE --out DIR [--mode serial|processes|fleet] [--scheduler ADDR] [--resume]
    vehicle kc [PRESET] --out DIR [--suspension double_wishbone|mcpherson|all]   K&C curves
    vehicle linkage-compare --out DIR                     linkage car vs equivalent car
    vehicle export RESULT_DIR -o FILE.parquet|.mat|.csv   a result where engineers work
    vehicle mjcf PRESET -o car.xml [--contact]            the composed MJCF of a car scene
    vehicle tyre-curves FILE.tir --out DIR                tyre curves (PNG and CSV)
    vehicle tyre FILE.tir --fz N --alpha RAD --kappa K --gamma RAD [--json] [--stiffness]
    vehicle --version, vehicle -q|-v COMMAND ...          version; less or more on stderr
    vehicle demo [--out DIR]                              what `make demo` runs

``--set PATH=VALUE`` is the override language of vehicle.overrides (vehicle and scenario
keys alike, e.g. ``suspension.front.spring_rate=30000``, ``initial.speed_kmh=40``); an error
it causes names the ``--set`` word and says it came from the command line.

To add a command: a function ``args -> exit code`` and one :class:`Command` line in
:data:`COMMANDS` naming the shared options it takes (and a function adding its own); a study
goes into :data:`STUDIES` the same way.

Every failure ends in one line on stderr and a non-zero exit:

====  ====================================================================================
2     bad input: a file, a value or an option (the line names the file and line or key or
      option, the value and what would be valid); an output path that cannot be written
3     the simulation diverged (the time and the likely cause)
1     a sweep finished with failed cases (listed in its summary.csv)
130   interrupted (Ctrl-C); a sweep says how to resume
141   the output pipe was closed (``vehicle tyre ... --json | head``)
70    an internal error (a bug): the exception in one line; ``-vv`` or ``VEHICLE_DEBUG=1``
      shows the traceback
====  ====================================================================================

Angles are printed in degrees and speeds in km/h here only; files hold SI units.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import re
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from vehicle.conventions import GRAVITY
from vehicle.userio import InputError, OutputError, atomic_write, check_output_dir


# ----------------------------------------------------------------------- option types --
def _type(name: str, fn):
    """An argparse type whose failures read ``--option VALUE: why``."""
    def convert(text):
        try:
            return fn(text)
        except OutputError as exc:  # names the path already
            raise argparse.ArgumentTypeError(str(exc)) from None
        except (InputError, ValueError) as exc:
            raise argparse.ArgumentTypeError(f"{text!r:.60}: {exc}") from None
    convert.__name__ = name
    return convert


def number(lo: float = -math.inf, hi: float = math.inf, open_lo: bool = False, unit: str = ""):
    """A finite float within [lo, hi] (lo excluded when ``open_lo``)."""
    def parse(text):
        v = float(text)
        if not math.isfinite(v):
            raise ValueError("must be a finite number")
        if (v <= lo if open_lo else v < lo) or v > hi:
            raise ValueError(f"must lie in {'(' if open_lo else '['}{lo:g}, {hi:g}]"
                             f"{' ' + unit if unit else ''}")
        return v
    return _type("number", parse)


def count(lo: int = 1, hi: int = 10 ** 6):
    """A whole number within [lo, hi]."""
    def parse(text):
        try:
            v = int(text)
        except ValueError:
            raise ValueError("must be a whole number") from None
        if not lo <= v <= hi:
            raise ValueError(f"must be a whole number from {lo} to {hi}")
        return v
    return _type("count", parse)


def _override(text):
    from vehicle.overrides import command_line_origin, parse_item

    return parse_item(text, command_line_origin(text))


def _out_dir(text):
    return check_output_dir(text, "")


def _out_file(text):
    p = Path(text)
    if p.is_dir():
        raise OutputError("is a folder; give a file name")
    check_output_dir(p.parent if str(p.parent) else ".", "the folder of -o")
    return p


def _scheduler(text):
    if not re.fullmatch(r"(tcp|tls|ucx|inproc|ws|wss)://[^\s/]+(:\d{1,5})?/?", text):
        raise ValueError("expected a Dask scheduler address such as tcp://host:8786")
    return text


def _loads(text):
    vals = [float(v) for v in text.split(",")]
    if not vals or not all(math.isfinite(v) and 0 < v <= 1e6 for v in vals):
        raise ValueError("give loads in N within (0, 1e6], comma-separated")
    return vals


def _version() -> str:
    """This package's version (its installed metadata, else pyproject's)."""
    from importlib import metadata

    try:
        return metadata.version("vehicle-mujoco")
    except metadata.PackageNotFoundError:   # run from a source tree that is not installed
        import tomllib

        root = Path(__file__).resolve().parents[1]
        return tomllib.loads((root / "pyproject.toml").read_text())["project"]["version"]


def version_text() -> str:
    """``vehicle --version``: this package, MuJoCo and the tyre kernel's compiler."""
    import platform

    import mujoco

    try:
        import numba
        jit = f"numba {numba.__version__}"
    except ImportError:   # pragma: no cover - numba is locked
        jit = "no numba"
    return (f"vehicle {_version()} (vehicle-mujoco; MuJoCo {mujoco.__version__}, {jit}, "
            f"Python {platform.python_version()})")


class _VersionAction(argparse.Action):
    """``--version``: the text is made when asked for (it imports MuJoCo and numba)."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS,
                 help=None):
        super().__init__(option_strings, dest=dest, default=default, nargs=0, help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        parser._print_message(version_text() + "\n", sys.stdout)   # as argparse's own
        parser.exit(0)


class _HelpFormatter(argparse.HelpFormatter):
    """Every option's help ends with its default and choices (when it has them)."""

    def _get_help_string(self, action):
        text = action.help or ""
        if action.choices is not None and "choices" not in text and not isinstance(
                action, argparse._SubParsersAction):
            text += f" (choices: {', '.join(str(c) for c in action.choices)})"
        if "default" not in text and action.option_strings and action.nargs != 0 \
                and action.default not in (None, argparse.SUPPRESS, [], "") \
                and not action.required:
            text += " (default: %(default)s)"
        return text


@dataclass(frozen=True)
class Option:
    """One option's declaration: its flags (or positional name) and argparse keywords."""

    flags: tuple[str, ...]
    kw: dict = field(default_factory=dict)


#: the options shared by several commands, declared once
OPTIONS: dict[str, Option] = {
    "preset": Option(("preset",), {"help": "vehicle preset name or vehicle file (.toml)"}),
    "scenario": Option(("scenario",), {"help": "shipped scenario name or scenario file"}),
    "set": Option(("--set",), {"action": "append", "default": [], "metavar": "PATH=VALUE",
                               "type": _type("override", _override),
                               "help": "override a vehicle or scenario key (vehicle."
                                       "overrides), repeatable"}),
    "out": Option(("--out",), {"required": True, "type": _type("folder", _out_dir),
                               "help": "output folder"}),
    "output": Option(("-o", "--output"), {"required": True, "type": _type("file", _out_file),
                                          "help": "output file"}),
    "json": Option(("--json",), {"action": "store_true", "help": "print JSON"}),
}
_BY_FLAG = {flag: opt for opt in OPTIONS.values() for flag in opt.flags if flag.startswith("-")}


def _add_option(p, name: str) -> None:
    opt = OPTIONS[name]
    p.add_argument(*opt.flags, **opt.kw)


class _SharedDeclarations:
    """Hands a module's ``add_argument`` calls to a parser, replacing the shared options
    (``--out``, ``--set``, ``-o``, ``--json``) by their one declaration in :data:`OPTIONS`
    (with its checks), keeping the module's default, help and whether it is required."""

    def __init__(self, parser):
        self._parser = parser

    def add_argument(self, *flags, **kw):
        opt = next((_BY_FLAG[f] for f in flags if f in _BY_FLAG), None)
        if opt is None:
            return self._parser.add_argument(*flags, **kw)
        spec = dict(opt.kw)
        for k in ("default", "help", "required"):
            if k in kw:
                spec[k] = kw[k]
        if "default" in kw and "required" not in kw:
            spec.pop("required", None)  # argparse checks a string default with the type
        return self._parser.add_argument(*opt.flags, **spec)

    def __getattr__(self, name):
        return getattr(self._parser, name)


# ----------------------------------------------------------------------------- commands --
def _cmd_info(args) -> int:
    from vehicle.derived import derive, summary_lines
    from vehicle.params import load_preset
    from vehicle.simulate import Simulation, make_car
    from vehicle.stability import analyse

    p = load_preset(args.preset, args.set)
    d = derive(p)
    linkage = _linkage_info(p)
    stab = analyse(Simulation(make_car(p), timestep=0.001))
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
                  f"{k['compliance_understeer'] * GRAVITY * dg:+.3f} deg/g (vehicle kc)")
    return 0


def _linkage_info(p) -> dict:
    """The K&C design figures of each linkage axle of ``p`` (vehicle.linkage.kc), by axle."""
    from vehicle import names

    out = {}
    for i, axle in enumerate(("front", "rear")):
        if p.axles[i].type in names.LINKAGE_TYPES:
            from vehicle.linkage.kc import installed_design
            from vehicle.tyres import make_tyre

            out[axle] = installed_design(p, make_tyre(p), i)
    return out


def _cmd_scenarios(args) -> int:
    from vehicle.scenario import list_scenarios

    rows = list_scenarios()
    width = max(len(n) for n, _, _ in rows)
    for name, desc, _ in rows:
        print(f"{name:<{width}}  {desc}")
    return 0


def _cmd_run(args) -> int:
    from vehicle.scenario_run import run_scenario

    run_scenario(args.scenario, args.out, args.set, vehicle=args.vehicle)
    return 0


def _render_command(name: str) -> Callable:
    def run(args) -> int:
        from vehicle.render import commands

        return getattr(commands, name)(args)
    return run


def _render_arguments(name: str) -> Callable:
    def add(p) -> None:
        from vehicle.render import commands

        getattr(commands, f"add_{name}_arguments")(p)
    return add


def _cmd_correlate(args) -> int:
    from vehicle.correlation import cross_check, headline

    report = cross_check(args.scenario, Path(args.out), args.set)
    print("\n".join(headline(report)))
    print(f"  report: {Path(args.out) / 'correlation.md'}")
    return 0


def _cmd_sweep(args) -> int:
    from vehicle.sweep import run_sweep

    mode = "dask" if args.scheduler else args.mode
    res = run_sweep(args.file, args.out, mode=mode, workers=args.workers,
                    resume=args.resume, scheduler=args.scheduler,
                    fleet_size=args.fleet_size, scheduler_timeout=args.scheduler_timeout)
    print(f"{res['finished']}/{res['cases']} cases finished ({res['failed']} failed) in "
          f"{res['wall_s']:.1f} s -> {args.out}/summary.csv")
    if args.plot:
        from vehicle.sweep_plots import plot_sweep

        for p in plot_sweep(Path(args.out)):
            print(f"  {p}")
    return 0 if res["failed"] == 0 else 1


def _sweep_arguments(p) -> None:
    p.add_argument("file", help="sweep file (or a shipped sweep's name)")
    p.add_argument("--mode", default="processes", choices=("serial", "processes", "fleet"),
                   help="serial: one case after another here; processes: one process per "
                        "core; fleet: many cars per MuJoCo model in each process")
    p.add_argument("--workers", type=count(1, 1024), default=None,
                   help="processes (default: all cores)")
    p.add_argument("--fleet-size", type=count(1, 4096), default=64,
                   help="cars per model in fleet mode")
    p.add_argument("--scheduler", type=_type("address", _scheduler), default=None,
                   help="Dask scheduler address (tcp://host:port)")
    p.add_argument("--scheduler-timeout", type=number(0.0, 600.0, open_lo=True, unit="s"),
                   default=10.0, help="seconds to wait for the scheduler (default 10)")
    p.add_argument("--resume", action="store_true", help="run only the missing cases")
    p.add_argument("--plot", action="store_true", help="write the sweep's plots")


def _cmd_enveloping(args) -> int:
    from vehicle.studies.enveloping_study import report

    for p in report(Path(args.out)):
        print(p)
    return 0


def _cmd_mjcf(args) -> int:
    from vehicle.mjcf_export import export
    from vehicle.params import load_preset
    from vehicle.tyres import make_tyre

    p = load_preset(args.preset, args.set)
    xml = export(p, make_tyre(p), contact=args.contact, version=_version())
    Path(args.output).parent.mkdir(parents=True, exist_ok=True)
    atomic_write(args.output, lambda f: f.write(xml))
    what = "approximate MuJoCo tyre contact" if args.contact else \
        "no tyre forces: see the comment at its top"
    print(f"wrote {args.output} ({what})")
    return 0


def _mjcf_arguments(p) -> None:
    p.add_argument("--contact", action="store_true",
                   help="give the tyres an approximate MuJoCo contact (cylinders on the "
                        "floor, Coulomb friction) so the car stands and rolls in plain "
                        "MuJoCo; without it the file has no tyre forces")


def _cmd_export(args) -> int:
    from vehicle.results import Result

    fmt = Path(args.output).suffix.lower()
    if fmt not in EXPORT_FORMATS:
        raise InputError(f"-o {args.output}: unknown format {fmt or '(no suffix)'!r}; valid: "
                         f"{', '.join(EXPORT_FORMATS)}")
    result = Result.load(args.result)
    path = result.export(args.output)
    print(f"wrote {path} ({len(result.channels)} channels x {len(result.time)} samples, "
          f"SI units{'' if fmt == '.csv' else ' kept with each channel'})")
    return 0


#: ``vehicle export -o FILE``: the format by the file's suffix (vehicle.results.Result.export)
EXPORT_FORMATS = (".parquet", ".mat", ".csv")


def _export_arguments(p) -> None:
    p.add_argument("result", help="result folder (from vehicle run: its result.npz)")


def _load_tyre(path: str):
    from vehicle.tyres.magic_formula import MagicFormulaTyre

    return MagicFormulaTyre.from_file(path)


def _cmd_tyre_curves(args) -> int:
    from vehicle.tyre_curves import write

    tyre = _load_tyre(args.file)
    for p in write(tyre, args.out, args.loads):
        print(p)
    return 0


def _tyre_curves_arguments(p) -> None:
    p.add_argument("file", help=".tir file")
    p.add_argument("--loads", type=_type("loads", _loads), default=None,
                   help="comma-separated loads in N (default 0.5, 1, 1.5 FNOMIN)")


def _cmd_tyre(args) -> int:
    import numpy as np

    from vehicle.tyres.magic_formula import PARAM_INDEX

    tyre = _load_tyre(args.file)
    file_side = 1 if tyre.tyre_side == "LEFT" else -1
    side = file_side if args.side is None else args.side
    longvl = float(tyre.params_for(side)[PARAM_INDEX["LONGVL"]])
    vx = longvl if args.vx is None else args.vx
    f = np.atleast_2d(tyre.forces(args.fz, args.kappa, args.alpha, args.gamma, vx,
                                  args.mu, side))[0]
    res = {"fz_N": args.fz, "kappa": args.kappa, "alpha_rad": args.alpha,
           "gamma_rad": args.gamma, "vx_m_per_s": vx,
           "side": "left" if side == 1 else "right", "file_tyreside": tyre.tyre_side,
           "fx_N": f[0], "fy_N": f[1], "mz_Nm": f[2], "my_Nm": f[3]}
    if args.stiffness:
        res.update(tyre_stiffness(tyre, args.fz, args.gamma, vx, args.mu, side))
    if hasattr(tyre, "limits_report"):
        res["clipped"] = tyre.limits_report(args.fz, args.kappa, args.alpha, args.gamma, side)
    if args.json:
        print(json.dumps({k: (float(v) if isinstance(v, (np.floating, float)) else v)
                          for k, v in res.items()}, indent=2, default=str))
    else:
        for k, v in res.items():
            print(f"{k:>32}: {v}")
    return 0


def tyre_stiffness(tyre, fz: float, gamma: float, vx: float, mu: float, side: int) -> dict:
    """The slip stiffnesses as MFeval reports them, signed, in ISO-W of the wheel on
    ``side``, at zero slip and the given load, inclination, speed and friction (the CLI's
    defaults: the file's LONGVL, INFLPRES and TYRESIDE):

    * ``Kxk_N`` = dFx/dkappa and ``Kya_N_per_rad`` = dFy/dalpha, the Magic Formula's own
      factors BCD (MFeval's ``Kxk``, ``Kya``: Kya < 0 for an ordinary tyre, as Fy opposes
      alpha in ISO-W);
    * ``dfx_dkappa_N`` and ``dfy_dalpha_N_per_rad``: the slopes of the whole model at the
      point (central differences, 1e-5 and 1e-4 rad), which include the shifts SHx, SHy
      and the camber terms; equal to the factors at zero camber and zero shifts.
    """
    import numpy as np

    da, dk = 1e-4, 1e-5
    f = np.atleast_2d(tyre.forces([fz] * 4, [dk, -dk, 0, 0], [0, 0, da, -da], [gamma] * 4,
                                  [vx] * 4, mu, side))
    out = {"dfx_dkappa_N": float((f[0, 0] - f[1, 0]) / (2 * dk)),
           "dfy_dalpha_N_per_rad": float((f[2, 1] - f[3, 1]) / (2 * da))}
    if hasattr(tyre, "coefficients"):
        c = tyre.coefficients(fz, 0.0, 0.0, gamma, vx, mu, side)
        out = {"Kxk_N": c["Kxk"], "Kya_N_per_rad": c["Kya"], **out}
    return out


def _tyre_arguments(p) -> None:
    p.add_argument("file", help=".tir file")
    p.add_argument("--fz", type=number(0.0, 1e6, unit="N"), required=True,
                   help="vertical load [N]")
    p.add_argument("--kappa", type=number(-10.0, 10.0), default=0.0, help="slip ratio [1]")
    p.add_argument("--alpha", type=number(-math.pi / 2, math.pi / 2, unit="rad"), default=0.0,
                   help="slip angle [rad], ISO sign")
    p.add_argument("--gamma", type=number(-math.pi / 4, math.pi / 4, unit="rad"), default=0.0,
                   help="inclination [rad], ISO sign")
    p.add_argument("--vx", type=number(-150.0, 150.0, unit="m/s"), default=None,
                   help="speed [m/s] (default: the file's LONGVL)")
    p.add_argument("--mu", type=number(0.0, 5.0, open_lo=True), default=1.0,
                   help="road friction scale [1]")
    p.add_argument("--side", type=int, default=None, choices=(1, -1),
                   help="wheel side, +1 left, -1 right (default: the file's TYRESIDE; the "
                        "other side mirrors the file)")
    p.add_argument("--stiffness", action="store_true",
                   help="also the slip stiffnesses at the point, signed as MFeval gives them "
                        "(Kxk, Kya: the Magic Formula's factors, and the model's slopes)")


def _cmd_demo(args) -> int:
    from vehicle.scenario_run import run_scenario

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


def _demo_arguments(p) -> None:
    p.add_argument("--side", action="store_true", help="side camera instead of chase")


def _run_arguments(p) -> None:
    p.add_argument("--vehicle", default=None, metavar="PRESET",
                   help="a preset name or vehicle file instead of the scenario's own")


def _hump_study(args) -> int:
    from vehicle.studies import hump_study

    return hump_study.main(args)


def _hump_study_arguments(p) -> None:
    from vehicle.studies import hump_study

    hump_study.add_arguments(p)


def _ride_study(args) -> int:
    from vehicle.studies import ride_study

    return ride_study.main(args)


def _ride_study_arguments(p) -> None:
    from vehicle.studies import ride_study

    ride_study.add_arguments(p)


def _kc(args) -> int:
    from vehicle.studies import kc_report

    return kc_report.main(args)


def _kc_arguments(p) -> None:
    from vehicle.studies import kc_report

    kc_report.add_arguments(p)


def _linkage_compare(args) -> int:
    from vehicle.studies import linkage_compare as compare

    return compare.main(args)


def _linkage_compare_arguments(p) -> None:
    from vehicle.studies import linkage_compare as compare

    compare.add_arguments(p)


# -------------------------------------------------------------------------------- table --
@dataclass(frozen=True)
class Command:
    """One sub-command: its name and help, the function it runs (``args -> exit code``),
    the shared options it takes (names in :data:`OPTIONS`, in order), a function adding its
    own arguments, and sub-commands of a group (``study``)."""

    name: str
    help: str
    run: Callable | None = None
    options: tuple[str, ...] = ()
    arguments: Callable | None = None
    subcommands: tuple["Command", ...] = ()
    defaults: dict = field(default_factory=dict)


#: ``vehicle study NAME``
STUDIES: tuple[Command, ...] = (
    Command("hump", "split and full-width hump, with and without bars", _hump_study,
            arguments=_hump_study_arguments),
    Command("ride", "random roads: FRFs against the ride model, comfort and road holding "
            "against speed, class, bars and dampers", _ride_study,
            arguments=_ride_study_arguments),
)

#: every ``vehicle`` sub-command, in the order of ``vehicle --help``
COMMANDS: tuple[Command, ...] = (
    Command("info", "derived quantities of a vehicle preset or file", _cmd_info,
            ("preset", "json", "set")),
    Command("scenarios", "list the shipped scenarios", _cmd_scenarios),
    Command("run", "run a scenario file (or a shipped scenario's name)", _cmd_run,
            ("scenario", "out", "set"), arguments=_run_arguments),
    Command("render", "render a result folder (or a scenario) to video",
            _render_command("render"), arguments=_render_arguments("render")),
    Command("compare", "side-by-side video of two results (or scenarios)",
            _render_command("compare"), arguments=_render_arguments("compare")),
    Command("view", "replay a result (or scenario) in MuJoCo's viewer",
            _render_command("view"), arguments=_render_arguments("view")),
    Command("correlate", "MuJoCo car against the planar model (report)", _cmd_correlate,
            ("scenario", "out", "set")),
    Command("sweep", "run a parameter sweep file", _cmd_sweep, ("out",),
            arguments=_sweep_arguments),
    Command("enveloping", "single- vs multi-point tyre contact over obstacles",
            _cmd_enveloping, ("out",)),
    Command("study", "the shipped studies (hump: the anti-roll bar finding; ride: random "
            "roads)", subcommands=STUDIES),
    Command("kc", "kinematics-and-compliance curves of a linkage suspension", _kc,
            arguments=_kc_arguments),
    Command("linkage-compare", "linkage car (front and/or rear linkage) against the "
            "equivalent car (report)", _linkage_compare, arguments=_linkage_compare_arguments),
    Command("export", "a result folder as Parquet, MATLAB .mat or CSV (by the suffix of -o; "
            "units kept)", _cmd_export, ("output",), arguments=_export_arguments),
    Command("mjcf", "write the composed MJCF of a car on a flat road (the tyre forces are "
            "the simulator's own: see --contact)", _cmd_mjcf, ("preset", "output", "set"),
            arguments=_mjcf_arguments),
    Command("tyre-curves", "plots and CSV of a .tir tyre's curves", _cmd_tyre_curves,
            ("out",), arguments=_tyre_curves_arguments),
    Command("tyre", "forces of a .tir tyre at one operating point", _cmd_tyre, ("json",),
            arguments=_tyre_arguments),
    Command("demo", "run and render the demo manoeuvre", _cmd_demo, arguments=_demo_arguments,
            defaults={"out": "out/demo"}),
)


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line: ``vehicle CMD: error: ...``."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def _add_verbosity(p, default) -> None:
    """``-v`` / ``-q`` (before or after the sub-command: ``default`` SUPPRESS on the latter,
    so that a sub-command's parser does not reset what the main one read)."""
    g = p.add_mutually_exclusive_group()
    g.add_argument("-v", "--verbose", action="count", default=default,
                   help="more detail on stderr (debug messages; -vv also an internal "
                        "error's traceback)")
    g.add_argument("-q", "--quiet", action="store_true", default=default,
                   help="only warnings and errors on stderr: no progress, no run summaries")


def _add(sub, cmd: Command) -> None:
    p = sub.add_parser(cmd.name, help=cmd.help, description=cmd.help,
                       formatter_class=_HelpFormatter)
    _add_verbosity(p, argparse.SUPPRESS)
    if cmd.subcommands:
        inner = p.add_subparsers(dest=f"{cmd.name}_command", required=True,
                                 parser_class=_Parser)
        for c in cmd.subcommands:
            _add(inner, c)
        return
    for name in cmd.options:
        _add_option(p, name)
    if "out" in cmd.defaults:
        p.add_argument("--out", type=OPTIONS["out"].kw["type"], default=cmd.defaults["out"],
                       help="output folder")
    if cmd.arguments is not None:
        cmd.arguments(_SharedDeclarations(p))
    p.set_defaults(fn=cmd.run, command=cmd.name)


def parser() -> argparse.ArgumentParser:
    ap = _Parser(prog="vehicle", description="Vehicle dynamics on MuJoCo.",
                 formatter_class=_HelpFormatter)
    ap.add_argument("--version", action=_VersionAction,
                    help="print the version (and MuJoCo's) and exit")
    _add_verbosity(ap, None)
    sub = ap.add_subparsers(dest="cmd", required=True, parser_class=_Parser,
                            metavar="COMMAND")
    for cmd in COMMANDS:
        _add(sub, cmd)
    return ap


# --------------------------------------------------------------------------------- main --
def _one_line(exc: BaseException) -> str:
    return " ".join(str(exc).split()) or type(exc).__name__


def main(argv=None) -> int:
    """Run ``vehicle`` with ``argv`` (default: the command line); returns the exit code."""
    code = _main(argv)
    if argv is None:  # a program about to exit: a late Ctrl-C must not add a traceback
        import signal

        signal.signal(signal.SIGINT, signal.SIG_IGN)
    return code


def _main(argv) -> int:
    args = parser().parse_args(argv)
    from vehicle.progress import configure

    configure(-1 if args.quiet else (args.verbose or 0))
    name = f"vehicle {args.cmd}"
    if getattr(args, "study_command", None):
        name += f" {args.study_command}"
    # -vv (or VEHICLE_DEBUG=1): an internal error's traceback too
    debug = os.environ.get("VEHICLE_DEBUG") == "1" or (args.verbose or 0) >= 2
    from vehicle.progress import log

    if log().isEnabledFor(10):   # logging.DEBUG (-v)
        log().debug(version_text())

    def fail(code: int, text: str) -> int:
        if debug:
            import traceback

            traceback.print_exc()
        try:
            print(f"{name}: {text}", file=sys.stderr)
        except (OSError, ValueError):
            pass
        return code

    def loaded(module: str, cls: str):
        """An exception class of a module already imported (else a class nothing raises)."""
        mod = sys.modules.get(module)
        return getattr(mod, cls) if mod is not None else _Never

    try:
        try:
            return args.fn(args)
        finally:
            sys.stdout.flush()
    except KeyboardInterrupt as exc:
        if isinstance(exc, loaded("vehicle.sweep", "Interrupted")):
            return fail(130, _one_line(exc))
        return fail(130, "interrupted; nothing half-written was kept")
    except BrokenPipeError:
        try:  # the reader went away (| head): no more output, no traceback at exit
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        except OSError:
            pass
        return fail(141, "output closed early (broken pipe)")
    except InputError as exc:
        return fail(2, f"error: {_one_line(exc)}")
    except MemoryError:
        return fail(2, "error: out of memory: the run is too large for this machine")
    except OSError as exc:
        where = f"{exc.filename}: " if exc.filename else ""
        return fail(2, f"error: {where}{exc.strerror or _one_line(exc)}")
    except Exception as exc:
        if isinstance(exc, loaded("vehicle.simulate", "SimulationDiverged")):
            return fail(3, f"error: the simulation diverged: {_one_line(exc)}")
        if isinstance(exc, (loaded("vehicle.render.video", "RenderError"), ValueError)):
            return fail(2, f"error: {_one_line(exc)}")
        return fail(70, f"internal error: {type(exc).__name__}: {_one_line(exc)} (set "
                    "VEHICLE_DEBUG=1 for the traceback)")


class _Never(Exception):
    """Stands for an exception class whose module was never imported."""


if __name__ == "__main__":
    sys.exit(main())
