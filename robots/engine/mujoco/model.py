"""The Go1 for MuJoCo, from the same example-robot-data URDF the PyBullet world loads, made
equivalent to what that world uses (robots.engine.pybullet.world):

* no visual shapes (PyBullet loads with URDF_IGNORE_VISUAL_SHAPES: its Go1 is the URDF's
  collision primitives, boxes, cylinders and spheres, so no mesh needs converting);
* fixed links fused into their parents (URDF_MERGE_FIXED_LINKS; MuJoCo's fusestatic), the
  inertias as the URDF gives them (URDF_USE_INERTIA_FROM_FILE; no inertia from geoms, no
  bounds); the trunk on a free joint;
* the URDF's joint limits and its joint damping (0.01 N m s/rad); its joint friction (0.2 N m)
  left out, as PyBullet leaves it out (measured: a free calf spun at 2 rad/s decays
  exponentially at about 3/s in PyBullet, with no Coulomb stop);
* no self-collision (PyBullet's loadURDF default): robot geoms collide with the ground and the
  terrain only (contype/conaffinity bits);
* contact friction 0.8 (PyBullet multiplies foot 0.8 by ground 1.0; MuJoCo takes the geom of
  higher priority, so the robot's geoms carry 0.8 at priority 1).

One change to the file's numbers: the dummy root link ``base`` (mass 1e-6) has an inertia
matrix with every entry 1e-6, which is singular; MuJoCo refuses it, so its off-diagonal entries
are set to 0 (its diagonal 1e-6 stays).
"""

from __future__ import annotations

import functools
import xml.etree.ElementTree as ET

import mujoco

from ...model.assets import go1_urdf_path
from ...model.constants import FOOT_FRICTION, GROUND_FRICTION

ROBOT_CONTYPE, ROBOT_CONAFFINITY = 2, 1
"""Robot geoms: they touch geoms whose conaffinity has bit 2 (the ground) and not each other."""
GROUND_CONTYPE, GROUND_CONAFFINITY = 1, 2
ROOT_BODY = "base"
"""The URDF's root link; the trunk, the IMU and the hip rotors are fused into it."""


@functools.lru_cache(maxsize=1)
def go1_mujoco_urdf() -> str:
    """The Go1 URDF text as MuJoCo compiles it: visuals and transmissions dropped, the root's
    singular inertia made diagonal, a <mujoco><compiler> element (fuse fixed links, inertias
    from the file)."""
    root = ET.parse(go1_urdf_path()).getroot()
    for link in root.findall("link"):
        for visual in link.findall("visual"):
            link.remove(visual)
        if link.get("name") == ROOT_BODY:
            inertia = link.find("inertial/inertia")
            for key in ("ixy", "ixz", "iyz"):
                inertia.set(key, "0")
    for transmission in root.findall("transmission"):
        root.remove(transmission)
    extension = ET.SubElement(root, "mujoco")
    ET.SubElement(extension, "compiler", discardvisual="true", fusestatic="true", balanceinertia="false",
                  boundmass="0", boundinertia="0", inertiafromgeom="false", angle="radian")
    return ET.tostring(root, encoding="unicode")


def go1_spec(physics_dt_s: float) -> mujoco.MjSpec:
    """A spec of the Go1 alone on a free joint (no ground yet), stepped by physics_dt_s."""
    spec = mujoco.MjSpec.from_string(go1_mujoco_urdf())
    spec.option.timestep = physics_dt_s
    spec.option.gravity = [0.0, 0.0, -9.81]
    spec.body(ROOT_BODY).add_freejoint(name="root")
    for joint in spec.joints:
        if joint.type == mujoco.mjtJoint.mjJNT_HINGE:
            joint.frictionloss = 0.0
    for geom in spec.geoms:
        geom.friction = [FOOT_FRICTION, 0.0, 0.0]
        geom.priority = 1
        geom.contype, geom.conaffinity = ROBOT_CONTYPE, ROBOT_CONAFFINITY
    return spec


def add_ground(spec: mujoco.MjSpec) -> mujoco.MjsGeom:
    """The ground plane (infinite, at z = 0) with the ground's friction."""
    return add_static_geom(spec, mujoco.mjtGeom.mjGEOM_PLANE, [0.0, 0.0, 0.0], [0.0, 0.0, 1.0], name="ground")


def add_static_geom(spec: mujoco.MjSpec, kind, pos, size, name: str = "", **extra) -> mujoco.MjsGeom:
    """A static geom in the world body, colliding with the robot, with the ground's friction."""
    geom = spec.worldbody.add_geom(type=kind, pos=list(pos), size=list(size), **extra)
    if name:
        geom.name = name
    geom.friction = [GROUND_FRICTION, 0.0, 0.0]
    geom.contype, geom.conaffinity = GROUND_CONTYPE, GROUND_CONAFFINITY
    geom.rgba = [0.55, 0.6, 0.55, 1.0]
    return geom
