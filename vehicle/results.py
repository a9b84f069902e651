"""Simulation results: ISO 8855 time histories, their units, the stored MuJoCo states for
replay, and their files (CSV with units in the header, NPZ, JSON metadata).

Channel definitions (signs: vehicle.conventions):
* ``time`` [s]: the simulation time of each sample (every output interval).
* ``drive_command``, ``brake_command`` [N m]: the driver's total drive and brake torque
  demands as asked (vehicle.drivers); what each wheel receives is in its per-corner
  drive and brake torque channels (below).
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
  fy_c`` [N] and ``mz_c`` [N m] in ISO-W, ``kappa_c`` [1], ``alpha_c``, ``gamma_c``,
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
* ``az`` [m/s^2]: vertical acceleration of the total CG, the sum of the tyre forces' vertical
  components over the car mass minus g (as ``ax``, ``ay``): 0 at rest and cruising on a flat
  road.
* computed after the run from the recorded state (vehicle.post_channels, which defines them):
  per corner ``spring_force_c``, ``damper_force_c``, ``bar_force_c`` [N] the suspension's
  wheel-equivalent forces (positive pushing the body up and the wheel down: an equivalent
  corner's static spring force is its sprung load, a linkage corner's the pad load its coil
  was preloaded for; the bar's is 0 while both wheels of the axle travel alike), and ``camber_c`` [rad] the ISO 8855 camber angle relative to the body
  (top leaning outboard positive), beside ``gamma_c``, the inclination to the road in ISO-W.
* dimensionless channels have the unit ``1`` (ISO 80000-1), spelled so in every file.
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
    "az": "m/s^2",
    "yaw_rate": "rad/s", "roll_rate": "rad/s", "pitch_rate": "rad/s", "side_slip": "rad", "side_slip_ground": "rad",
    "steer": "rad", "steer_command": "rad", "steering_wheel_angle": "rad",
    "steer_command_fl": "rad", "steer_command_fr": "rad",
    "drive_command": "N m", "brake_command": "N m", "body_twist": "rad",
}
_CORNER_UNITS = {"travel": "m", "fz": "N", "fx": "N", "fy": "N", "mz": "N m", "kappa": "1",
                 "alpha": "rad", "gamma": "rad", "steer": "rad", "omega": "rad/s",
                 "drive_torque": "N m", "brake_torque": "N m", "deflection": "m", "vx": "m/s"}
#: per-corner channels computed after the run (vehicle.post_channels)
_POST_CORNER_UNITS = {"spring_force": "N", "damper_force": "N", "bar_force": "N",
                      "camber": "rad"}
for _q, _u in {**_CORNER_UNITS, **_POST_CORNER_UNITS}.items():
    for _c in CORNERS:
        UNITS[f"{_q}_{_c}"] = _u
CORNER_QUANTITIES = tuple(_CORNER_UNITS)   # those copied from the tyre kernel's outputs

#: Human names of the channels, for plots and video overlays (the unit is ``UNITS[name]``;
#: vehicle.display converts it for display). A corner's name ends with its corner (FL ...).
LABELS = {
    "time": "time", "x": "x position", "y": "y position", "z": "CG height", "heave": "heave",
    "yaw": "yaw angle", "pitch": "pitch", "roll": "roll", "vx": "longitudinal velocity",
    "vy": "lateral velocity", "speed": "speed", "ax": "longitudinal acceleration",
    "ay": "lateral acceleration", "yaw_rate": "yaw rate", "roll_rate": "roll rate",
    "pitch_rate": "pitch rate", "side_slip": "side-slip angle",
    "side_slip_ground": "side-slip angle at ground", "steer": "road-wheel steer",
    "steer_command": "commanded steer", "steering_wheel_angle": "steering-wheel angle",
    "drive_command": "drive torque command", "brake_command": "brake torque command",
    "body_twist": "body twist",
}
_CORNER_LABELS = {"travel": "travel", "fz": "Fz", "fx": "Fx", "fy": "Fy", "mz": "Mz",
                  "kappa": "slip ratio", "alpha": "slip angle", "gamma": "camber",
                  "steer": "steer", "omega": "wheel speed", "drive_torque": "drive torque",
                  "brake_torque": "brake torque", "deflection": "tyre deflection",
                  "vx": "contact vx", "steer_command": "commanded steer"}
for _q, _l in _CORNER_LABELS.items():
    for _c in CORNERS:
        LABELS[f"{_q}_{_c}"] = f"{_l} {_c.upper()}"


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

    def units(self) -> dict[str, str]:
        """Every channel's unit (``"1"`` for a dimensionless one), by channel name."""
        return {n: self.unit(n) for n in self.channels}

    # -- where engineers work -------------------------------------------------------------
    def to_pandas(self):
        """The channels as a ``pandas.DataFrame``: one column per channel (SI units, ISO
        8855 signs), ``time`` among them; ``df.attrs["units"]`` maps each column to its
        unit. (The metadata stays in ``self.meta``: pandas copies ``attrs`` on every
        operation, and a rough road's metadata is large.)"""
        import pandas as pd

        df = pd.DataFrame({n: np.asarray(v) for n, v in self.channels.items()})
        df.attrs["units"] = self.units()
        return df

    def to_parquet(self, path: str | Path) -> Path:
        """Write the channels to a Parquet file (pyarrow): one float64 column per channel,
        each field carrying its unit in its metadata (key ``unit``), the file's metadata the
        result's ``meta`` as JSON (key ``vehicle.meta``). Read back with
        :meth:`read_parquet` (or pandas / pyarrow / MATLAB's parquetread)."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        fields = [pa.field(n, pa.float64(), metadata={"unit": self.unit(n)})
                  for n in self.channels]
        table = pa.Table.from_arrays(
            [pa.array(np.asarray(v, dtype=float)) for v in self.channels.values()],
            schema=pa.schema(fields, metadata={
                "vehicle.meta": json.dumps(_jsonable(self.meta), default=str)}))
        path = Path(path)
        _atomic(path, lambda f: pq.write_table(table, f), binary=True)
        return path

    @classmethod
    def read_parquet(cls, path: str | Path) -> "Result":
        """A Result from a file written by :meth:`to_parquet` (channels and meta; the units
        are checked against this version's: a mismatch is an error naming the channel)."""
        import pyarrow.parquet as pq

        table = pq.read_table(path)
        channels = {}
        for fld in table.schema:
            unit = (fld.metadata or {}).get(b"unit", b"").decode()
            if fld.name in UNITS and unit != UNITS[fld.name]:
                raise ValueError(f"{path}: channel {fld.name!r} is in [{unit}], this "
                                 f"version's unit is [{UNITS[fld.name]}]")
            channels[fld.name] = table.column(fld.name).to_numpy()
        raw = (table.schema.metadata or {}).get(b"vehicle.meta")
        return cls(channels=channels, meta=json.loads(raw) if raw else {})

    def to_mat(self, path: str | Path) -> Path:
        """Write a MATLAB ``.mat`` file (scipy.io, version 5, compressed) holding the struct
        ``channels`` (one column vector per channel: ``channels.ay``), the struct ``units``
        (the same field names, each its unit as text) and ``meta_json`` (the metadata as JSON
        text: ``jsondecode(meta_json)`` in MATLAB)."""
        from scipy.io import savemat

        path = Path(path)
        data = {"channels": {n: np.asarray(v, dtype=float) for n, v in self.channels.items()},
                "units": self.units(),
                "meta_json": json.dumps(_jsonable(self.meta), default=str)}
        _atomic(path, lambda f: savemat(f, data, do_compression=True, oned_as="column"),
                binary=True)
        return path

    @classmethod
    def read_mat(cls, path: str | Path) -> "Result":
        """A Result from a file written by :meth:`to_mat` (channels and meta)."""
        from scipy.io import loadmat

        z = loadmat(path, squeeze_me=True, struct_as_record=False, chars_as_strings=True)
        ch = z["channels"]
        channels = {n: np.atleast_1d(np.asarray(getattr(ch, n), dtype=float))
                    for n in ch._fieldnames}
        meta = json.loads(str(z["meta_json"])) if "meta_json" in z else {}
        return cls(channels=channels, meta=meta)

    def export(self, path: str | Path) -> Path:
        """Write the channels to ``path`` in the format its suffix names: ``.parquet``,
        ``.mat`` or ``.csv`` (units in the header)."""
        path = Path(path)
        writers = {".parquet": self.to_parquet, ".mat": self.to_mat, ".csv": self.to_csv}
        if path.suffix.lower() not in writers:
            raise ValueError(f"{path}: unknown export format {path.suffix!r}; valid: "
                             f"{', '.join(writers)}")
        return writers[path.suffix.lower()](path)

    def to_csv(self, path: str | Path) -> Path:
        """Write the channels as CSV, each header cell ``name [unit]``."""
        names = self.names()
        header = ",".join(f"{n} [{self.unit(n)}]" for n in names)
        table = np.column_stack([self.channels[n] for n in names])
        path = Path(path)
        _atomic(path, lambda f: np.savetxt(f, table, delimiter=",", header=header,
                                           comments="", fmt="%.9g"))
        return path

    # -- files ----------------------------------------------------------------------------------
    def save(self, directory: str | Path) -> Path:
        """Write ``channels.csv``, ``channels.parquet``, ``result.npz`` and ``meta.json``
        atomically into a folder."""
        out = Path(directory)
        out.mkdir(parents=True, exist_ok=True)
        self.to_csv(out / "channels.csv")
        self.to_parquet(out / "channels.parquet")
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
