"""A scenario run into its output folder: channels.csv, result.npz, meta.json and
summary.json (vehicle.results, vehicle.metrics), written atomically.

This is what ``vehicle run`` does (vehicle.cli) and what scripts call:

    from vehicle.scenario_run import run_scenario
    result, summary = run_scenario("iso7401_step_80kmh", "out/step", ["vehicle.mass=1500"])

It sits above the scenario (vehicle.scenario) and the summary of a run (vehicle.metrics,
which reads the scenario's ``[metrics]`` table), so that neither imports the other back.
"""
from __future__ import annotations

import time
from pathlib import Path

from vehicle import metrics
from vehicle import overrides as ovl
from vehicle.figure_units import units_of
from vehicle.progress import log
from vehicle.results import write_json
from vehicle.scenario import Scenario, load_scenario
from vehicle.simulate import SimulationDiverged
from vehicle.userio import check_output_dir, output_folder, token


def run_scenario(scenario, out, overrides=None, quiet: bool = False, vehicle=None) -> tuple:
    """Run a scenario (a Scenario, a name or a file) with overrides and write its folder
    ``out`` (channels.csv, result.npz, meta.json, summary.json) atomically: the folder
    appears complete or not at all. A run that diverges leaves, as complete, the run up to
    its last plausible sample and ``diverged.json`` (vehicle.simulate.SimulationDiverged).
    ``vehicle``: a preset name or vehicle file (relative to the working directory) instead
    of the scenario's [vehicle] preset, the same as the override ``vehicle.preset``.
    Returns (result, summary)."""
    sc = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    ovs = ovl.parse(overrides)
    if vehicle:
        path = Path(vehicle)
        ovs = [ovl.Override("vehicle.preset", str(path.resolve()) if path.suffix == ".toml"
                            else str(vehicle), f"--vehicle {token(str(vehicle))[1:-1]} "
                            "(command line)")] + ovs
    if ovs:
        sc = sc.with_overrides(ovs)
    out = check_output_dir(out)
    t0 = time.perf_counter()
    log().debug(f"{sc.name}: {sc.duration:g} s at timestep {sc.timestep:g} s, output every "
                f"{sc.output_interval:g} s; overrides: {[o.path for o in ovs] or 'none'}")
    try:
        result = sc.run()
    except SimulationDiverged as exc:  # the run up to its last plausible sample, complete
        with output_folder(out, markers=("diverged.json",)) as tmp:
            exc.save(tmp)
        exc.args = (f"{exc}; that run and diverged.json are in {out}",)
        raise
    wall = time.perf_counter() - t0
    summ = metrics.summary(result, sc)
    summ["scenario"] = sc.name
    summ["wall_time_s"] = wall
    if sc.metrics_not_computed:
        summ["metrics_not_computed"] = dict(sc.metrics_not_computed)
    summ["units"] = units_of(summ)   # every figure's unit (vehicle.figure_units)
    with output_folder(out, markers=("summary.json",)) as tmp:
        result.save(tmp)
        write_json(tmp / "summary.json", summ)
    if not quiet:
        log().info(run_line(sc.name, result.meta, time.perf_counter() - t0, out))
    return result, summ


def run_line(name: str, meta: dict, total_s: float, out) -> str:
    """The one-line run summary, each time figure saying what it measures: the stepping
    loop's wall time and its real-time factor (simulated time over loop time; the model
    build, the first-call compilation, metrics and files excluded) and the whole command's
    wall time."""
    return (f"{name}: {meta['duration']:.2f} s simulated; stepping loop {meta['wall_time_s']:.2f}"
            f" s wall = {meta['realtime_factor']:.0f}x real time; {total_s:.2f} s wall in all "
            f"(build, run, metrics, files) -> {out}")


__all__ = ["run_scenario", "run_line"]
