"""Simulation results: ISO 8855 time histories, their units, the stored MuJoCo states for
replay, and their files (CSV with units in the header, NPZ, JSON metadata).

Channel definitions (signs: vehicle.conventions):
* ``x, y, z``: sprung-CG position in earth axes [m]; ``heave`` = z minus its design value.
* ``yaw, pitch, roll`` [rad]: ISO z-y-x Euler angles of the body (yaw unwrapped).
* ``vx, vy`` [m/s], ``ax, ay`` [m/s^2]: velocity and acceleration of the *total* CG (all
  bodies of the car) in the intermediate frame; the accelerations are the sum of the tyre
  forces and gravity over the car mass (Newton's law for the car, no differentiation).
* ``speed`` [m/s]; ``yaw_rate`` [rad/s] about the earth z axis; ``roll_rate``,
  ``pitch_rate`` [rad/s] about the body x and y axes; ``side_slip`` = atan2(vy, vx) [rad];
  ``side_slip_ground`` [rad] the same for the body point on the ground below the total CG
  (the roll axis of the equivalent suspension), whose velocity excludes the CG's sideways
  swing as the body rolls: the point whose motion a planar (roll-free) model describes.
* per corner ``c`` in fl, fr, rl, rr: ``travel_c`` suspension jounce [m], ``fz_c, fx_c,
  fy_c`` [N] and ``mz_c`` [N m] in ISO-W, ``kappa_c`` [-], ``alpha_c``, ``gamma_c``,
  ``steer_c`` [rad], ``omega_c`` wheel spin [rad/s], ``drive_torque_c``, ``brake_torque_c``
  [N m], ``deflection_c`` tyre radial deflection [m], ``vx_c`` the contact point's
  longitudinal speed in ISO-W [m/s]. ``kappa_c`` and ``alpha_c`` are the slips the tyre
  model is evaluated at (the deflection states' slips plus the damping's share,
  vehicle.contact "Friction bound"), so ``fx_c, fy_c, mz_c`` are the tyre model's forces at
  ``fz_c, kappa_c, alpha_c, gamma_c, vx_c`` and the road's mu.
* steer [rad], positive left: ``steer`` the actual bicycle-equivalent road-wheel angle (the
  mean of ``steer_fl`` and ``steer_fr``); ``steer_c`` each wheel's actual steer angle, the
  heading of its spin axis in the car body's frame about the body's z axis (the upright's
  orientation: a linkage corner's real toe and steer, compliance included; a rear wheel's
  toe); ``steer_command`` the commanded bicycle-equivalent angle (what the driver asked,
  before the ``steering.max_road_wheel_angle`` limit), ``steer_command_fl``,
  ``steer_command_fr`` its Ackermann split as commanded to each front wheel, and
  ``steering_wheel_angle`` the driver's steering-wheel angle, steer_command x
  ``steering.ratio``. The actual angles follow the commands through the steering's own
  dynamics (vehicle.contact: the steer hinge's equality, the tie rods).
* ``body_twist`` [rad] (torsionally flexible bodies only): roll of the front part of the body
  relative to the rear part (about +x, ISO sign); ``roll`` is the rear part's.

Metadata (``meta``, ``meta.json``) besides the car, tyre, road and timing: ``stability``
(the largest stable timestep, highest natural frequency and the mode setting the limit,
vehicle.stability), ``contact_validity`` (vehicle.enveloping.contact_validity: whether the
contact model is valid on the road, and why not), and, for the run up to the last plausible
sample that a SimulationDiverged carries, ``diverged`` (what went wrong).
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from vehicle.conventions import CORNERS
from vehicle.userio import atomic_write

UNITS = {
    "time": "s", "x": "m", "y": "m", "z": "m", "heave": "m", "yaw": "rad", "pitch": "rad",
    "roll": "rad", "vx": "m/s", "vy": "m/s", "speed": "m/s", "ax": "m/s^2", "ay": "m/s^2",
    "yaw_rate": "rad/s", "roll_rate": "rad/s", "pitch_rate": "rad/s", "side_slip": "rad", "side_slip_ground": "rad",
    "steer": "rad", "steer_command": "rad", "steering_wheel_angle": "rad",
    "steer_command_fl": "rad", "steer_command_fr": "rad",
    "drive_command": "N m", "brake_command": "N m", "body_twist": "rad",
}
_CORNER_UNITS = {"travel": "m", "fz": "N", "fx": "N", "fy": "N", "mz": "N m", "kappa": "1",
                 "alpha": "rad", "gamma": "rad", "steer": "rad", "omega": "rad/s",
                 "drive_torque": "N m", "brake_torque": "N m", "deflection": "m", "vx": "m/s"}
for _q, _u in _CORNER_UNITS.items():
    for _c in CORNERS:
        UNITS[f"{_q}_{_c}"] = _u
CORNER_QUANTITIES = tuple(_CORNER_UNITS)


def channel(channels: dict, name: str) -> np.ndarray:
    """``channels[name]``, or a KeyError that lists the channels there are."""
    try:
        return channels[name]
    except KeyError:
        raise KeyError(f"no channel {name!r}; channels: {', '.join(channels)}") from None


@dataclass
class Result:
    """Time histories of one car. ``channels[name]`` are 1-D arrays of equal length."""

    channels: dict[str, np.ndarray]
    meta: dict = field(default_factory=dict)
    states: dict[str, np.ndarray] = field(default_factory=dict)

    def __getitem__(self, name: str) -> np.ndarray:
        return channel(self.channels, name)

    @property
    def time(self) -> np.ndarray:
        return self.channels["time"]

    def names(self) -> list[str]:
        return list(self.channels)

    def unit(self, name: str) -> str:
        return UNITS.get(name, "")

    # -- files ----------------------------------------------------------------------------------
    def save(self, directory: str | Path) -> Path:
        """Write ``channels.csv``, ``result.npz`` and ``meta.json`` atomically into a folder."""
        out = Path(directory)
        out.mkdir(parents=True, exist_ok=True)
        names = self.names()
        header = ",".join(f"{n} [{self.unit(n)}]" for n in names)
        table = np.column_stack([self.channels[n] for n in names])
        _atomic(out / "channels.csv",
                lambda f: np.savetxt(f, table, delimiter=",", header=header, comments="",
                                     fmt="%.9g"))
        arrays = {f"ch_{n}": v for n, v in self.channels.items()}
        arrays.update({f"st_{n}": v for n, v in self.states.items()})
        _atomic(out / "result.npz", lambda f: np.savez_compressed(f, **arrays), binary=True)
        _atomic(out / "meta.json", lambda f: f.write(json.dumps(_jsonable(self.meta), indent=2)))
        return out

    @classmethod
    def load(cls, directory: str | Path) -> "Result":
        d = Path(directory)
        npz = d / "result.npz"
        if not npz.exists():
            raise FileNotFoundError(f"{d}: no result.npz (is this a result folder?)")
        with np.load(npz, allow_pickle=False) as z:
            channels = {k[3:]: z[k] for k in z.files if k.startswith("ch_")}
            states = {k[3:]: z[k] for k in z.files if k.startswith("st_")}
        meta = json.loads((d / "meta.json").read_text()) if (d / "meta.json").exists() else {}
        return cls(channels=channels, meta=meta, states=states)

    @staticmethod
    def read_csv(path: str | Path) -> dict[str, np.ndarray]:
        """Channels from a ``channels.csv`` (names without the units)."""
        path = Path(path)
        with path.open() as f:
            header = f.readline().strip().split(",")
        names = [h.split(" [")[0] for h in header]
        data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
        return {n: data[:, i] for i, n in enumerate(names)}


def _atomic(path: Path, write, binary: bool = False) -> None:
    """Write to a temporary file beside ``path``, fsync and rename: never a half-written file;
    the mode follows the umask (vehicle.userio.atomic_write)."""
    atomic_write(path, write, binary)


def write_json(path: Path, obj) -> None:
    _atomic(Path(path), lambda f: f.write(json.dumps(_jsonable(obj), indent=2)))


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, (np.floating, np.integer)):
        return obj.item()
    if isinstance(obj, float) and not np.isfinite(obj):
        return None
    if isinstance(obj, Path):
        return str(obj)
    return obj
