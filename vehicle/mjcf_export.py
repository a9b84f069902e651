"""The MJCF of a car for use outside the simulator (``vehicle mjcf``), honest about what it
lacks: the tyre forces are the simulator's own compiled callback (vehicle.contact), which no
MJCF holds. The file says so in a comment at its top; with ``contact`` the tyres get an
approximate MuJoCo contact instead, and the comment says that."""
from __future__ import annotations

from vehicle import names
from vehicle.build import CarSpec, build_scene
from vehicle.params import VehicleParams

MJCF_NO_TYRES = (
    "Exported by vehicle {version} (vehicle mjcf): the car's bodies, joints, springs, dampers, "
    "anti-roll bars and actuators as the simulator builds them, on a flat road. This file has "
    "NO TYRE FORCES. In the simulator each tyre is a compiled callback (vehicle.contact: "
    "radial deflection, transient slips, the .tir or Fiala model), not a MuJoCo contact, and "
    "that callback is not part of any MJCF: loaded in plain MuJoCo this car falls through "
    "the road. Run vehicle mjcf with its contact option for an approximate MuJoCo contact, or "
    "run the car with the simulator (vehicle run, vehicle.simulate).")
MJCF_APPROXIMATE_CONTACT = (
    "Exported by vehicle {version} (vehicle mjcf, contact option): the car's bodies, joints, "
    "springs, dampers, anti-roll bars and actuators as the simulator builds them, on a flat "
    "road, with an APPROXIMATE tyre contact: each tyre is a MuJoCo cylinder colliding with the "
    "floor, with MuJoCo's soft contact and Coulomb friction (mu = {mu:g}) instead of the "
    "simulator's tyre model (vehicle.contact: radial deflection, slip stiffnesses, the .tir "
    "or Fiala model, relaxation). The car stands at about its design height and rolls; its "
    "handling is not the simulator's. The actuators that the tyre callback drives (brake, "
    "tyre_state) are inert here.")


def export(params: VehicleParams, tyre, contact: bool = False, version: str = "") -> str:
    """The MJCF text of a car on a flat road for use outside the simulator (``vehicle mjcf``):
    the drawn variant (same bodies, joints and actuators as the physics model, plus the shell
    and wheels to look at; MjSpec.to_xml writes 6 significant digits), with a comment at its
    top that says what it lacks. ``contact``: the tyre geoms collide with the floor plane (an
    approximate MuJoCo contact, friction the road's; see :data:`MJCF_APPROXIMATE_CONTACT`)."""
    from vehicle.road import Road

    import mujoco

    from vehicle.simulate import Simulation

    road = Road()
    spec, _ = build_scene([CarSpec(params, tyre)], road, visual=True)
    # the travel stops as the simulator sets them in its compiled model (N/m at the wheel:
    # vehicle.build.set_bump_stop)
    sim = Simulation(CarSpec(params, tyre), road)
    for j in range(sim.model.njnt):
        name = mujoco.mj_id2name(sim.model, mujoco.mjtObj.mjOBJ_JOINT, j) or ""
        if name.endswith("/" + names.SUSPENSION_JOINT):
            spec.joint(name).solref_limit = [float(v) for v in sim.model.jnt_solref[j]]
    if contact:
        floor = spec.geom(names.FLOOR)
        for g in spec.geoms:
            if g.name.endswith("/" + names.TYRE_GEOM):
                # collides with the floor only (floor conaffinity 2), not with the car
                g.contype, g.conaffinity, g.condim = int(floor.conaffinity), 0, 3
                g.friction = [road.friction, 0.005, 0.0001]
    note = (MJCF_APPROXIMATE_CONTACT if contact else MJCF_NO_TYRES).format(
        version=version or "", mu=road.friction).replace("--", "-")
    xml = spec.to_xml()
    head, sep, rest = xml.partition("<mujoco")
    end = rest.index(">") + 1
    return f"{head}{sep}{rest[:end]}\n  <!-- {note} -->{rest[end:]}"



