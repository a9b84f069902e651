"""ISO 3888 severe lane change, the run's evaluation: pass/fail of a run through the
scenario's track (:func:`evaluate`), a run at a given entry speed and the highest entry speed
passed (:func:`highest_passing_speed`). The tracks, cones and the footprint test, with the
standard's dimensions and the pass criteria: vehicle.manoeuvres.iso3888_track.
"""
from __future__ import annotations

import math

import numpy as np

from vehicle import signals as m
from vehicle.conventions import GRAVITY, kmh, mps
from vehicle.manoeuvres import params_of, steer_command
from vehicle.manoeuvres.iso3888_track import (PART1_SECTIONS, PART2_SECTIONS, Lane, Track,
                                              clearances, cone_strikes, design_line,
                                              double_lane_change, footprint,
                                              obstacle_avoidance, track_for)
from vehicle.scenario import load_scenario


def evaluate(result, scenario=None, cone_radius: float | None = None, track: Track = None,
             params=None) -> dict:
    """Pass/fail of one run through the scenario's course (or ``track``)."""
    if params is None:
        params = params_of(scenario, result)
    if track is None:
        course = getattr(scenario, "course", None)
        track = getattr(course, "track", None)
        if track is None:
            raise ValueError("iso3888 needs a [course] of type iso3888_1 or iso3888_2")
    r = track.cone_radius if cone_radius is None else cone_radius
    cones = track.cones()
    g = params.raw["geometry"]
    x_off = 0.5 * (params.a - params.b)
    t, x, y, yaw = result["time"], result["x"], result["y"], result["yaw"]
    d = clearances(x, y, yaw, cones, g["body_length"], g["body_width"], x_off, r)
    strikes = cone_strikes(t, x, y, yaw, cones, g["body_length"], g["body_width"], x_off, r)
    missed = []
    for lane in track.lanes:  # through every gate: the CG between its edges
        sel = (x >= lane.x0) & (x <= lane.x1)
        if not sel.any() or np.any((y[sel] < lane.y_right) | (y[sel] > lane.y_left)):
            missed.append(lane.section)
    t_in = m.crossing_time(t, x, track.entry_x, rising=True)
    t_out = m.crossing_time(t, x, track.exit_x, rising=True)
    completed = math.isfinite(t_out) and bool(np.max(np.abs(yaw)) < math.pi / 2) and \
        bool(np.max(np.abs(result["roll"])) < math.radians(45.0))
    j = int(np.argmin(d.min(axis=0)))
    return {"standard": track.standard,
            "passed": bool(completed and not strikes and not missed),
            "completed": completed, "n_cones_struck": len(strikes), "cones_struck": strikes,
            "gates_missed": missed,
            "n_cones": len(cones),
            "entry_speed_kmh": kmh(m.value_at(t, result["speed"], t_in)),
            "exit_speed_kmh": kmh(m.value_at(t, result["speed"], t_out))
            if math.isfinite(t_out) else float("nan"),
            "min_clearance_m": float(d[:, j].min()), "closest_cone": list(cones[j]),
            "peak_abs_ay_g": float(np.max(np.abs(result["ay"]))) / GRAVITY,
            "peak_abs_yaw_rate_deg_per_s": math.degrees(float(np.max(np.abs(
                result["yaw_rate"])))),
            "peak_abs_steer_deg": math.degrees(float(np.max(np.abs(steer_command(result)))))}


def run_at(scenario, speed_kmh: float, simulation=None, overrides=None) -> dict:
    """The scenario with entry (initial and target) speed ``speed_kmh``, evaluated."""
    sc = with_speed(scenario, speed_kmh)
    return evaluate(sc.run(overrides, simulation=simulation), scenario=sc)


def with_speed(scenario, speed_kmh: float):
    """The scenario entered at ``speed_kmh`` (initial speed and speed target), its duration
    stretched if needed to reach 20 m beyond the track's exit (with 20 % to spare for a
    coasting car)."""
    course = scenario.course
    duration = scenario.duration
    if course is not None and course.track is not None:
        need = 1.2 * (course.track.exit_x + 20.0 - scenario.initial_x) / mps(speed_kmh)
        duration = max(duration, need)
    return scenario.with_changes(duration=duration, **{
        "initial.speed_kmh": speed_kmh, "initial.speed": None, "driver.speed_kmh": speed_kmh,
        "driver.speed": None})


def highest_passing_speed(scenario, start_kmh: float = 50.0, stop_kmh: float = 140.0,
                          coarse_kmh: float = 5.0, fine_kmh: float = 1.0, overrides=None
                          ) -> dict:
    """The highest entry speed [km/h] passed on the scenario's track: a coarse upward scan
    until the first failure, then a fine scan between the last pass and that failure.
    Passing is not always monotonic in speed; the runs are all reported."""
    if isinstance(scenario, str):
        scenario = load_scenario(scenario)
    sim = scenario.simulation(overrides)
    runs = []

    def trial(v):
        res = run_at(scenario, v, sim, overrides)
        runs.append({"speed_kmh": v, "passed": res["passed"],
                     "n_cones_struck": res["n_cones_struck"],
                     "min_clearance_m": res["min_clearance_m"]})
        return res["passed"]

    best = None
    v = start_kmh
    while v <= stop_kmh + 1e-9:
        if not trial(v):
            break
        best = v
        v += coarse_kmh
    else:
        return {"highest_passing_kmh": best, "limited_by_search": True, "runs": runs}
    if best is not None:
        u = best + fine_kmh
        while u < v - 1e-9:
            if not trial(u):
                break
            best = u
            u += fine_kmh
    return {"highest_passing_kmh": best, "limited_by_search": False, "runs": runs}


__all__ = ["evaluate", "run_at", "with_speed", "highest_passing_speed", "Lane", "Track",
           "design_line", "double_lane_change", "obstacle_avoidance", "footprint",
           "clearances", "cone_strikes", "track_for", "PART1_SECTIONS", "PART2_SECTIONS"]
