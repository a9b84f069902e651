"""A compiled run: the kernel samples the state and runs the drivers itself.

Simulation.run (vehicle.simulate) steps MuJoCo in long ``mj_step`` calls when every car's
driver is made of the shipped pieces (vehicle.driver_kernel.encode). The pipeline's run buffer
``mbuf`` then holds the sampling plan, each car's driver table and state, and the record area;
at each due sample the step kernel writes the record row and the next commands
(vehicle.contact.kernel.record_sample), at the very point of the step where the Python loop
does, so both paths give the same numbers.

Run buffer layout (``RB_*``, ``RC_*``, ``REC_CAR``: vehicle.contact.layout)::

    [header NRB][per car NRC][driver tables][driver states][record area: n rows]

A record row: ``t``, per car ``(steer, drive, brake, cg_x, cg_y, cg_z, cgv_x, cgv_y, cgv_z)``,
then the wheels' output rows (nw x NOUT), qpos (nq), qvel (nv), act (na).
"""
from __future__ import annotations

import numpy as np

from vehicle.contact.layout import (NCM, NOUT, NRB, NRC, RB_ACTIVE, RB_CARS, RB_DUE, RB_N, RB_NA,
                                    RB_NEXT, RB_NQ, RB_OUT_DT, RB_REC, RB_ROW, RB_T_START,
                                    RB_TOL, RC_CHASSIS, RC_MASS, RC_RADIUS, RC_ROOT, RC_STATE,
                                    RC_TAB, RC_TAB_N, REC_CAR)


def row_length(n_cars: int, n_wheels: int, nq: int, nv: int, na: int) -> int:
    """Floats per record row."""
    return 1 + REC_CAR * n_cars + n_wheels * NOUT + nq + nv + na


def run_buffer(cars: list[dict], encoded: list[tuple[np.ndarray, np.ndarray]], n: int,
               t_start: float, out_dt: float, tol: float, n_wheels: int, nq: int, nv: int,
               na: int) -> np.ndarray:
    """The run buffer of a compiled run of ``n`` samples every ``out_dt`` from ``t_start``.

    ``cars``: per car ``{"chassis", "root", "mass", "radius"}`` (body ids, kg, m);
    ``encoded``: per car its driver's (table, state) (vehicle.driver_kernel.encode). The buffer
    is made active: the kernel records from the first step at ``t_start`` on."""
    ncar = len(cars)
    row = row_length(ncar, n_wheels, nq, nv, na)
    sizes = [NRB, ncar * NRC] + [tab.size for tab, _ in encoded] + [st.size for _, st in encoded]
    rec = int(np.sum(sizes))
    mbuf = np.zeros(rec + n * row)
    mbuf[RB_T_START], mbuf[RB_OUT_DT], mbuf[RB_N], mbuf[RB_NEXT] = t_start, out_dt, n, 0
    mbuf[RB_DUE], mbuf[RB_TOL] = t_start - tol, tol
    mbuf[RB_CARS], mbuf[RB_REC], mbuf[RB_ROW] = NRB, rec, row
    mbuf[RB_NQ], mbuf[RB_NA] = nq, na
    k = NRB + ncar * NRC
    offsets = []
    for tab, _ in encoded:
        mbuf[k:k + tab.size] = tab
        offsets.append((k, tab.size))
        k += tab.size
    for c, (car, (_, st)) in enumerate(zip(cars, encoded)):
        b = NRB + c * NRC
        mbuf[b + RC_CHASSIS], mbuf[b + RC_ROOT] = car["chassis"], car["root"]
        mbuf[b + RC_MASS], mbuf[b + RC_RADIUS] = car["mass"], car["radius"]
        mbuf[b + RC_TAB], mbuf[b + RC_TAB_N] = offsets[c]
        mbuf[b + RC_STATE] = k
        mbuf[k:k + st.size] = st
        k += st.size
    mbuf[RB_ACTIVE] = 1.0
    return mbuf


def samples_taken(mbuf: np.ndarray) -> int:
    """Record rows written so far."""
    return int(mbuf[RB_NEXT])


def records(mbuf: np.ndarray, n_cars: int, n_wheels: int, nq: int, nv: int, na: int) -> dict:
    """The record area as the arrays Simulation.run's Python loop fills (copies):
    ``t`` (n,), ``cmd``, ``cg``, ``cgvel`` (n, n_cars, 3), ``out`` (n, n_wheels, NOUT),
    ``qpos`` (n, nq), ``qvel`` (n, nv), ``act`` (n, na)."""
    n = int(mbuf[RB_N])
    row = int(mbuf[RB_ROW])
    area = mbuf[int(mbuf[RB_REC]):int(mbuf[RB_REC]) + n * row].reshape(n, row)
    k = 1 + REC_CAR * n_cars
    per_car = area[:, 1:k].reshape(n, n_cars, REC_CAR)
    out = area[:, k:k + n_wheels * NOUT].reshape(n, n_wheels, NOUT)
    k += n_wheels * NOUT
    return {"t": area[:, 0].copy(), "cmd": per_car[:, :, 0:3].copy(),
            "cg": per_car[:, :, 3:6].copy(), "cgvel": per_car[:, :, 6:9].copy(),
            "out": out.copy(), "qpos": area[:, k:k + nq].copy(),
            "qvel": area[:, k + nq:k + nq + nv].copy(),
            "act": area[:, k + nq + nv:k + nq + nv + na].copy()}


__all__ = ["run_buffer", "records", "row_length", "samples_taken", "NCM"]
