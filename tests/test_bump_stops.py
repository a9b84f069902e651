"""The suspension's travel stops act at the vehicle file's ``bump_stop_rate`` [N/m at the
wheel] (vehicle.build.set_bump_stop). The car is pushed down onto its stops by a steady force
on the body, settles, and each stop's force and penetration are read from MuJoCo's own
constraint rows (efc_force, efc_pos): their ratio is the stop's rate, mapped to the joint's
coordinate by the wheel-travel scale (1 for the equivalent corner's slide; a linkage arm's
hinge: travel per radian squared). Tolerance 1 %: the row is held beyond the impedance's
1 mm width and settled (residual velocity terms below 0.1 %). Without the mapping the stops
were about 560 times stiffer than the file says."""
from __future__ import annotations

import mujoco
import numpy as np
import pytest

from vehicle import callbacks
from vehicle.conventions import CORNER_AXLE
from vehicle.simulate import Simulation, make_car

CASES = {"sedan": ("sedan", None), "van": ("van", None),
         "sedan, double wishbone front": ("sedan", {"suspension.front.type": "double_wishbone"})}


@pytest.mark.parametrize("case", list(CASES))
def test_a_stop_pushes_back_at_its_rate(case):
    preset, overrides = CASES[case]
    sim = Simulation(make_car(preset, overrides))
    m, d = sim.model, sim.data
    ci = sim.car_index[0]
    sim.reset()
    weight = ci.mass * 9.81
    d.xfrc_applied[ci.chassis, 2] = -2.0 * weight      # three times the car's weight on its wheels
    with callbacks.installed(d, sim.pipeline):
        mujoco.mj_step(m, d, nstep=8000)
    joints = [int(np.flatnonzero(m.jnt_qposadr == q)[0]) for q in ci.susp_qpos]
    seen = 0
    for i in range(d.nefc):
        if d.efc_type[i] != mujoco.mjtConstraint.mjCNSTR_LIMIT_JOINT or d.efc_id[i] not in joints:
            continue
        corner = joints.index(int(d.efc_id[i]))
        scale = float(ci.susp_scale[corner])
        pen = -(d.efc_pos[i] - d.efc_margin[i])           # in the joint's coordinate
        assert pen * abs(scale) > 2e-3, "the stop must be held beyond the impedance's width"
        rate = ci.params.axles[CORNER_AXLE[corner]].bump_stop_rate
        assert d.efc_force[i] / pen == pytest.approx(rate * scale ** 2, rel=0.01), corner
        seen += 1
    assert seen == 4


def test_the_exported_model_has_the_same_stops():
    """`vehicle mjcf` writes the stops as the simulator sets them (6 significant digits)."""
    from vehicle import names
    from vehicle.mjcf_export import export

    car = make_car("sedan")
    sim = Simulation(car)
    exported = mujoco.MjModel.from_xml_string(export(car.params, car.tyre))
    n = 0
    for j in range(sim.model.njnt):
        name = mujoco.mj_id2name(sim.model, mujoco.mjtObj.mjOBJ_JOINT, j) or ""
        if name.endswith("/" + names.SUSPENSION_JOINT):
            k = mujoco.mj_name2id(exported, mujoco.mjtObj.mjOBJ_JOINT, name)
            np.testing.assert_allclose(exported.jnt_solref[k], sim.model.jnt_solref[j],
                                       rtol=1e-5)
            n += 1
    assert n == 4
