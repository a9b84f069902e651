"""Fleet mode: sweep cases that share a model structure run as N cars in one MjModel.

The cars are attached under their own prefixes (``car0/``, ``car1/``, ...) at the same place
on the same road; they never touch (the car collision classes exclude each other,
mjcf/car.xml), every wheel of every car is evaluated by one kernel call per step
(vehicle.contact), each car has its own driver. Cases may differ in any vehicle parameter
and in the initial and target speeds; cases that differ in the road, the duration or the
step cannot share a model and run in separate fleets (:func:`fleet_key`).

:func:`run_fleet` runs parsed scenarios as one fleet; :func:`run_batch` is what a sweep's
worker runs for one batch of cases (vehicle.sweep): an invalid case fails alone, and a fleet
that fails (one car diverging stops the shared model) is run again case by case, so that
one bad car does not sink the others.
"""
from __future__ import annotations

import json
import traceback
from pathlib import Path

from vehicle.build import CarSpec
from vehicle.params import is_vehicle_path
from vehicle.tyres import make_tyre

#: scenario keys that may differ between the cars of one fleet (besides vehicle keys)
FLEET_SCENARIO_KEYS = ("initial.", "driver.speed", "speed_kmh")


def fleet_key(case: dict) -> str:
    """Cases with equal keys can share one model (their other values agree)."""
    shared = {k: v for k, v in case.items()
              if not (is_vehicle_path(k) or k.startswith(FLEET_SCENARIO_KEYS))}
    return json.dumps(shared, sort_keys=True, default=str)


def run_fleet(scenarios, metrics_names=(), time_histories=False):
    """Run parsed scenarios (same road, duration, step) as one fleet; one record each."""
    from vehicle import metrics as metrics_mod
    from vehicle.simulate import Simulation

    first = scenarios[0]
    for s in scenarios[1:]:
        if (s.duration, s.timestep, s.output_interval) != (first.duration, first.timestep,
                                                           first.output_interval):
            raise ValueError("fleet cases must share duration, timestep and output interval")
        if s.road != first.road:
            raise ValueError("fleet cases must share the road")
    specs, drivers = [], []
    for k, s in enumerate(scenarios):
        params = s.vehicle()
        specs.append(CarSpec(params, make_tyre(params), f"car{k}"))
        drivers.append(s.driver(params))
    sim = Simulation(specs, first.road, first.timestep, lateral_spacing=0.0)
    sim.reset(speeds=[s.initial_speed for s in scenarios], x0=[s.initial_x for s in scenarios])
    results = sim.run(first.duration, drivers, first.output_interval)
    results = results if isinstance(results, list) else [results]
    records = []
    for s, r in zip(scenarios, results):
        r.meta["scenario"] = {"name": s.name, "description": s.description,
                              "path": str(s.path) if s.path else None, "raw": s.raw}
        summ = metrics_mod.summary(r, s)
        missing = [m for m in metrics_names if m not in summ]
        if missing:
            raise KeyError(f"unknown metric(s) {missing}")
        rec = {"metrics": {m: summ[m] for m in metrics_names} if metrics_names else summ,
               "simulated_s": r.meta["duration"], "wall_s": r.meta["wall_time_s"] / len(results),
               "fleet_size": len(results)}
        if time_histories:
            rec["_channels"] = r.channels
        records.append(rec)
    return records


def error_text(exc: BaseException) -> str:
    """The error of a failed case, for its failure file: type, message, the last frames."""
    return "".join(traceback.format_exception_only(type(exc), exc)).strip() + "\n" + \
        "".join(traceback.format_tb(exc.__traceback__)[-3:])


def run_batch(base_raw: dict, base_path: str | None, cases: list, metrics_names=(),
              time_histories: bool = False) -> list:
    """One sweep batch: ``cases`` a list of (index, case dict, overrides); returns
    [(index, record, error text)] (vehicle.sweep.run_task)."""
    from vehicle.scenario import from_dict

    format_error = error_text
    out, scenarios, ok = [], [], []
    for i, case, ovs in cases:
        try:
            scenarios.append(from_dict(base_raw, Path(base_path) if base_path else None,
                                       overrides=ovs))
            ok.append((i, case, ovs))
        except Exception as exc:  # an invalid case fails alone
            out.append((i, None, format_error(exc)))
    if not ok:
        return out
    try:
        records = run_fleet(scenarios, metrics_names, time_histories)
    except Exception:
        if len(ok) == 1:
            records = None
        else:  # one bad car must not sink the others: each alone
            for (i, case, _), sc in zip(ok, scenarios):
                try:
                    out.append((i, {"case": case, **run_fleet([sc], metrics_names,
                                                              time_histories)[0]}, None))
                except Exception as exc:
                    out.append((i, None, format_error(exc)))
            return out
    if records is None:
        try:
            records = run_fleet(scenarios, metrics_names, time_histories)
        except Exception as exc:
            return out + [(ok[0][0], None, format_error(exc))]
    for (i, case, _), rec in zip(ok, records):
        out.append((i, {"case": case, **rec}, None))
    return out
