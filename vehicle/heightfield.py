"""The heightfield tile: a MuJoCo hfield's heights and where it lies on the road (earth axes,
vehicle.conventions; metres). Made by the road's features (vehicle.road) and the rough
sections (vehicle.roughness), put into the model by vehicle/build.py.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class HeightfieldPatch:
    """A MuJoCo heightfield covering one feature. ``heights[row, col]``: rows along y.

    The patch spans x in [x0, x0 + 2 rx], y in [y0, y0 + 2 ry]; MuJoCo's hfield geom sits at
    its centre with size (rx, ry, elevation range, base).
    """

    x0: float
    y0: float
    rx: float
    ry: float
    heights: np.ndarray = field(repr=False)

    @property
    def nrow(self) -> int:
        return self.heights.shape[0]

    @property
    def ncol(self) -> int:
        return self.heights.shape[1]

    @property
    def z_min(self) -> float:
        return float(self.heights.min())

    @property
    def z_range(self) -> float:
        return max(float(self.heights.max() - self.heights.min()), 1e-6)

    def normalized(self) -> np.ndarray:
        """Row-major elevation in [0, 1], first row at -y (as in MjModel.hfield_data)."""
        return ((self.heights - self.z_min) / self.z_range).ravel()


__all__ = ["HeightfieldPatch"]
