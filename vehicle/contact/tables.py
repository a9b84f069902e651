"""The Python side: packing a model, its road and its tyres into the kernel's tables
(``TyrePipeline``, one per MjData), the wheel bindings, and the view over MjData's memory.
"""
from __future__ import annotations

import ctypes

import mujoco
import numpy as np

from vehicle.conventions import GRAVITY
from vehicle.contact.layout import *  # noqa: F401,F403  (the table layout's names)
from vehicle.contact.kernel import step_kernel
from vehicle.contact.road_lookup import radial_spring_rate
from vehicle.tyres.dispatch import TYRE_PYTHON, tyre_constants, tyre_model_id
from vehicle.contact.wheel import carcass_damping, low_speed_damping_for
from vehicle.contact.car_constants import CarConstants


def _span_view(arrays: list[np.ndarray], keepalive) -> tuple[np.ndarray, list[int]]:
    """A float64 view spanning the memory of ``arrays`` and each one's offset in it.

    MjData (MjModel) keeps its fixed-size arrays in one buffer, so one view covers them all.
    An empty array (no equality constraints, say) is given offset 0: it is never indexed.
    """
    for a in arrays:
        if a.dtype != np.float64 or not a.flags.c_contiguous:
            raise TypeError("span_view needs C-contiguous float64 arrays")
    full = [a for a in arrays if a.size]
    addrs = [a.ctypes.data for a in full]
    lo = min(addrs)
    hi = max(ad + a.nbytes for ad, a in zip(addrs, full))
    if (hi - lo) > 2 ** 31 or any((ad - lo) % 8 for ad in addrs):
        raise RuntimeError("MuJoCo arrays are not in one aligned buffer")
    n = (hi - lo) // 8
    view = np.ctypeslib.as_array((ctypes.c_double * n).from_address(lo))
    offsets = [(a.ctypes.data - lo) // 8 if a.size else 0 for a in arrays]
    return view, offsets


class WheelBinding:
    """Indices of one wheel in the compiled model (built by vehicle.simulate)."""

    __slots__ = ("car", "corner", "side", "axle", "upright", "wheel", "root", "spin_dof",
                 "act_adr", "ctrl_x", "ctrl_y", "brake", "steer", "steer_map")

    def __init__(self, **kw):
        """``brake``, ``steer``: the wheel's actuator ids (-1: none; vehicle.build);
        the steer actuator's ctrl is the ``steer_map`` polynomial of the wheel's road-wheel
        angle (the identity for a steer hinge's servo)."""
        self.steer_map = STEER_MAP_IDENTITY
        self.brake = self.steer = -1
        for k, v in kw.items():
            setattr(self, k, v)


class TyrePipeline:
    """Packs the model, the road and the tyres into the kernel's tables, and is the callback.

    One pipeline serves one MjData (its views and outputs); :meth:`for_data` makes the
    pipeline of another MjData of the same model (threads, ``mujoco.rollout``): the kernel
    writes only MjData and the pipeline's own outputs, never the shared MjModel.

    Attributes
    ----------
    out : ndarray, (n_wheels, NOUT)
        Per-wheel outputs of the last evaluation, columns OUT_COLUMNS (SI, ISO-W / world).
    cmd : ndarray, (n_cars, NCM)
        The command rows (t0, t1, steer0, steer1, drive0, drive1, brake0, brake1) per car:
        a view of MjData.userdata (car k's row at userdata[NCM k : NCM (k + 1)]), so the
        commands are part of the MjData like every other input.
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, wheels: list[WheelBinding],
                 cars: list[CarConstants], tyres: list, road, road_patch_geoms: list[int]):
        self.model, self.data = model, data
        self.wheels = wheels
        self.tyres = tyres  # one per wheel (shared objects allowed)
        nw, ncar = len(wheels), len(cars)
        if model.nuserdata < ncar * NCM:
            raise ValueError(f"the model holds {model.nuserdata} userdata numbers; the tyre "
                             f"pipeline keeps {NCM} command numbers per car there: "
                             f"nuserdata >= {ncar * NCM} needed (vehicle.build sets it)")
        self._dbuf, doff = self._data_view(data)
        # the run buffer (vehicle.contact.run); inactive outside Simulation.run's compiled path
        self._mbuf = np.zeros(NRB)
        models = [tyre_model_id(t) for t in tyres]
        self.python_tyres = any(mid == TYRE_PYTHON for mid in models)
        rows = [np.asarray(t.params_for(wb.side), dtype=float) if t.force_kernel is not None
                else np.zeros(1) for t, wb in zip(tyres, wheels)]
        ntp = max(len(r) for r in rows)
        road_tab = self._road_table(model, road, road_patch_geoms)
        sizes = [nw * NWP, nw * ntp, ncar * NCP, len(road_tab), nw * NOUT, NDIAG, model.nv,
                 ncar * NCOUT]
        starts = np.concatenate([[0], np.cumsum(sizes)]).astype(int)
        fw = np.zeros(int(starts[-1]))
        iw = np.zeros(HEADER + nw * NWI, dtype=np.int64)
        iw[H_NW], iw[H_NCAR] = nw, ncar
        iw[H_NPATCH] = len(road_patch_geoms)
        for h, off in zip(DATA_HEADERS, doff):
            iw[h] = off
        iw[H_WP], iw[H_TP], iw[H_CAR], iw[H_ROAD], iw[H_OUT] = starts[:5]
        iw[H_DIAG], iw[H_NV], iw[H_DOFLIM], iw[H_COUT] = starts[5], model.nv, starts[6], \
            starts[7]
        fw[starts[6]:starts[7]] = QVEL_LIMIT
        iw[H_NTP] = ntp
        iw[H_NOUT] = NOUT
        wp = fw[starts[0]:starts[1]].reshape(nw, NWP)
        tp = fw[starts[1]:starts[2]].reshape(nw, ntp)
        for w, (wb, t, r, mid) in enumerate(zip(wheels, tyres, rows, models)):
            car = cars[wb.car]
            i = HEADER + w * NWI
            iw[i + WI_UPRIGHT], iw[i + WI_WHEEL], iw[i + WI_ROOT] = wb.upright, wb.wheel, wb.root
            iw[i + WI_SPIN_DOF], iw[i + WI_ACT] = wb.spin_dof, wb.act_adr
            iw[i + WI_CTRL_X], iw[i + WI_CTRL_Y] = wb.ctrl_x, wb.ctrl_y
            iw[i + WI_STEER], iw[i + WI_BRAKE] = wb.steer, wb.brake
            iw[i + WI_CAR], iw[i + WI_SIDE] = wb.car, wb.side
            iw[i + WI_TRAVEL_QPOS] = -1     # no travel check until set_travel_limits
            iw[i + WI_MODEL] = mid
            wp[w, WP_R0] = t.unloaded_radius
            wp[w, WP_KZ] = t.vertical_stiffness
            wp[w, WP_CZ] = t.vertical_damping
            wp[w, WP_DRIVE_SPLIT] = car.drive_split[wb.axle] / 2.0
            wp[w, WP_STEER_C1:WP_STEER_C5 + 1] = wb.steer_map
            wp[w, WP_BRAKE_SPLIT] = car.brake_split[wb.axle] / 2.0
            # no spin inertia (a rig): the low-speed damping is not limited by one
            i_spin = car.spin_inertia[wb.axle] if car.spin_inertia is not None else 0.0
            wp[w, WP_CLOW] = low_speed_damping_for(
                car.low_speed_damping, i_spin if car.spin_inertia is not None else np.inf,
                t.unloaded_radius, model.opt.timestep)
            wp[w, WP_VLOW] = car.low_speed
            wp[w, WP_TRANSIENT] = 1.0 if car.transient else 0.0
            fz0 = car.static_corner_load[wb.axle]
            npts = int(car.contact_points)
            wp[w, WP_NPTS] = npts
            if npts > 1:
                wp[w, WP_THMAX] = car.contact_half_angle
                wp[w, WP_KR] = radial_spring_rate(t.unloaded_radius, t.vertical_stiffness,
                                                  fz0 / t.vertical_stiffness, npts,
                                                  wp[w, WP_THMAX])
            sig, (mux, muy), c_kappa, c_alpha = tyre_constants(t, fz0, wb.side)
            wp[w, WP_SIGK], wp[w, WP_SIGA] = sig
            # slip (and tan slip angle) per newton of load at which the linear spring reaches
            # the peak friction force, at the static load (the low-speed deflection bound)
            wp[w, WP_KLIN] = mux / c_kappa
            wp[w, WP_ALIN] = muy / c_alpha
            wp[w, WP_CKAPPA], wp[w, WP_CALPHA] = c_kappa, c_alpha
            wp[w, WP_SPIN_INERTIA] = i_spin
            # the brake's step prediction (_brakes): h / I of the wheel's spin
            wp[w, WP_H_OVER_I] = model.opt.timestep / wp[w, WP_SPIN_INERTIA] \
                if wp[w, WP_SPIN_INERTIA] > 0.0 else 0.0
            # carcass damping: damping ratio zeta of the deflection spring C/sigma against the
            # wheel's spin inertia (longitudinal) and the corner's share of the car (lateral)
            zeta = car.carcass_damping_ratio
            wp[w, WP_CX] = carcass_damping(c_kappa, wp[w, WP_SIGK],
                                           i_spin / t.unloaded_radius ** 2, zeta)
            wp[w, WP_CY] = carcass_damping(c_alpha, wp[w, WP_SIGA], fz0 / GRAVITY, zeta)
            tp[w, :len(r)] = r
        cp = fw[starts[2]:starts[3]].reshape(ncar, NCP)
        for c, car in enumerate(cars):
            cp[c] = (car.wheelbase, car.track_front, car.ackermann, car.max_torque,
                     car.max_power, car.max_steer)
        fw[starts[3]:starts[4]] = road_tab
        # road heights are addressed relative to fw: shift the patch offsets
        for k in range(len(road_patch_geoms)):
            fw[starts[3] + 3 + k * NRP + 6] += starts[3]
        self.iw, self.fw = iw, fw
        self._slices = {"out": slice(int(starts[4]), int(starts[5])),
                        "diag": slice(int(starts[5]), int(starts[6])),
                        "car_out": slice(int(starts[7]), int(starts[8]))}
        self._tp = tp
        self._bind_outputs()

    def set_travel_limits(self, qpos_adr, scale, lo, hi) -> None:
        """The plausible travel of each wheel [m]: the suspension joint at ``qpos_adr``
        times ``scale`` must stay within [lo, hi] (arrays of shape (n_wheels,))."""
        for w, wb in enumerate(self.wheels):
            self.iw[HEADER + w * NWI + WI_TRAVEL_QPOS] = self.iw[H_QPOS] + int(qpos_adr[w])
            row = self.iw[H_WP] + w * NWP
            self.fw[row + WP_TRAVEL_SCALE] = scale[w]
            self.fw[row + WP_TRAVEL_LO] = lo[w]
            self.fw[row + WP_TRAVEL_HI] = hi[w]
            # a wheel's spin has its own, energy, bound (_check_wheel)
            self.fw[self.iw[H_DOFLIM] + wb.spin_dof] = np.inf

    @staticmethod
    def _data_view(data: mujoco.MjData):
        """One float64 view over the MjData arrays the kernel reads and writes, and the
        offset of each (DATA_HEADERS order) in it: the same offsets for every MjData of
        one model (MuJoCo lays them out in one buffer by the model's sizes)."""
        return _span_view([data.xpos, data.xmat, data.xipos, data.cvel, data.subtree_com,
                           data.qvel, data.act, data.ctrl, data.xfrc_applied, data.userdata,
                           data.qfrc_applied, data.qpos, data.subtree_linvel, data.xquat],
                          data)

    def _bind_outputs(self) -> None:
        ncar = int(self.iw[H_NCAR])
        self.cmd = self.data.userdata[:ncar * NCM].reshape(ncar, NCM)
        self.out = self.fw[self._slices["out"]].reshape(len(self.wheels), NOUT)
        self.diag = self.fw[self._slices["diag"]]
        self.car_out = self.fw[self._slices["car_out"]].reshape(ncar, NCOUT)

    def for_data(self, data: mujoco.MjData) -> "TyrePipeline":
        """The pipeline of another MjData of the same model: copies of the tables as they
        are now (its own outputs and diagnostics), views on ``data``."""
        if data.model.nq != self.model.nq or data.model.nu != self.model.nu:
            raise ValueError("for_data: the MjData belongs to another model")
        dbuf, doff = self._data_view(data)
        if [int(self.iw[h]) for h in DATA_HEADERS] != list(doff):
            raise ValueError("for_data: the MjData's memory layout differs from this model's")
        other = object.__new__(TyrePipeline)
        other.__dict__.update(self.__dict__)
        other.__dict__.pop("_registry_row", None)
        other.data, other._dbuf, other._mbuf = data, dbuf, np.zeros(NRB)
        other.iw, other.fw = self.iw.copy(), self.fw.copy()
        other._bind_outputs()
        return other

    @staticmethod
    def _road_table(model, road, patch_geoms) -> np.ndarray:
        """Road table; the heights come from the compiled model's heightfields."""
        head = [road.grade, road.friction, len(patch_geoms)]
        ntile, tile_x0, tile_length = road.tile_index()
        tiles = [ntile, tile_x0, tile_length, len(patch_geoms) - ntile]
        rows, heights = [], []
        offset = 3 + NRP * len(patch_geoms) + NRT
        for g in patch_geoms:
            hf = model.geom_dataid[g]
            nrow, ncol = int(model.hfield_nrow[hf]), int(model.hfield_ncol[hf])
            rx, ry, zr, _ = model.hfield_size[hf]
            adr = model.hfield_adr[hf]
            data = model.hfield_data[adr:adr + nrow * ncol].astype(np.float64)
            pos = model.geom_pos[g]
            z = pos[2] + zr * data
            rows += [pos[0] - rx, pos[1] - ry, 2 * rx / (ncol - 1), 2 * ry / (nrow - 1), ncol,
                     nrow, offset]
            heights.append(z)
            offset += z.size
        return np.concatenate([np.asarray(head + rows + tiles, dtype=float)] + heights)

    # -- the callback --------------------------------------------------------------------------
    def __call__(self, m, d):
        mb = self._mbuf
        if mb[RB_ACTIVE] != 0.0 and d.time >= mb[RB_DUE]:
            mujoco.mj_subtreeVel(m, d)   # a sample is due: the CG velocity it records
        if self.python_tyres:
            self._python_path(d)
        else:
            step_kernel(d.time, self._dbuf, self._mbuf, self.iw, self.fw, MODE_FULL)

    def _python_path(self, d):
        step_kernel(d.time, self._dbuf, self._mbuf, self.iw, self.fw, MODE_KINEMATICS)
        out = self.out
        mu = self.fw[self.iw[H_ROAD] + RD_FRICTION]
        groups: dict[int, list[int]] = {}
        for w, t in enumerate(self.tyres):
            groups.setdefault(id(t), []).append(w)
        for ws in groups.values():
            t = self.tyres[ws[0]]
            idx = np.asarray(ws)
            sides = np.array([self.wheels[w].side for w in ws])
            f = t.forces(out[idx, O_FZ], out[idx, O_KAPPA], out[idx, O_ALPHA],
                         out[idx, O_GAMMA], out[idx, O_VX], mu, sides)
            f = np.asarray(f, dtype=float)
            out[idx, O_FX], out[idx, O_FY] = f[:, 0], f[:, 1]
            out[idx, O_MZ], out[idx, O_MY] = f[:, 2], f[:, 3]
        step_kernel(d.time, self._dbuf, self._mbuf, self.iw, self.fw, MODE_APPLY)

    def set_command(self, t0: float, t1: float, steer0, steer1, drive0, drive1, brake0, brake1):
        """Commands for all cars, linear from t0 to t1 (arrays of shape (n_cars,))."""
        c = self.cmd
        c[:, CM_T0], c[:, CM_T1] = t0, t1
        c[:, CM_STEER0], c[:, CM_STEER1] = steer0, steer1
        c[:, CM_DRIVE0], c[:, CM_DRIVE1] = drive0, drive1
        c[:, CM_BRAKE0], c[:, CM_BRAKE1] = brake0, brake1
