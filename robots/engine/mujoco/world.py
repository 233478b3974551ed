"""The MuJoCo world of one Go1 (:class:`MuJoCoWorld`, the MuJoCo implementation of
:class:`robots.engine.protocol.PhysicsWorld`): the Go1 of :mod:`.model` on the ground plane, a
terrain of robots.model.terrain on it (:mod:`.terrain`), torque PD on the eight driven joints,
hip abduction locked at 0, the readings, snapshots and camera frames (:mod:`.render`).

After ``mj_step`` MuJoCo's derived quantities (body frames) are those of the step's start;
the readings recompute the kinematics of the current state first (``mj_kinematics``, which
writes no state ``mj_step`` reads), as PyBullet's readings are of the state after its step.
"""

from __future__ import annotations

import mujoco
import numpy as np

from ...model.constants import (
    ABDUCTION_JOINTS,
    CALF_LENGTH_M,
    DRIVEN_JOINTS,
    FOOT_RADIUS_M,
    JOINT_LIMITS,
    JOINTS,
    LEGS,
)
from ...model.terrain import terrain_geometry, terrain_height_m
from ..protocol import RobotState, WorldConfig, read_state
from . import render
from .model import ROOT_BODY, add_ground, go1_spec
from .terrain import build_terrain

_STATE = mujoco.mjtState.mjSTATE_INTEGRATION
"""What a snapshot holds: time, qpos, qvel, act, warm start, controls, applied forces, equality flags."""


def _wxyz_to_xyzw(q) -> tuple:
    return (float(q[1]), float(q[2]), float(q[3]), float(q[0]))


class MuJoCoWorld:
    """Ground (with ``config.terrain`` built from ``config.seed``) and Go1 in a MuJoCo model of
    its own (``model``, ``data``), stepped by ``config.physics_dt_s``.

    ``qpos_adr`` / ``dof_adr`` map the URDF joint names to MuJoCo's qpos and dof addresses;
    ``driven_q``, ``driven_v`` are those of the 8 driven joints (DRIVEN_JOINTS order).
    Hip abduction is locked at 0 by a joint equality constraint (PyBullet: a position motor
    limited to the URDF effort; MuJoCo's equality is not force-limited).
    """

    def __init__(self, config: WorldConfig):
        self.terrain, self.terrain_seed = config.terrain, config.seed
        self._geometry = terrain_geometry(config.terrain, config.seed)
        spec = go1_spec(config.physics_dt_s)
        add_ground(spec)
        build_terrain(spec, self._geometry)
        for name in ABDUCTION_JOINTS:
            spec.add_equality(type=mujoco.mjtEq.mjEQ_JOINT, name1=name, data=[0.0] * 12, objtype=mujoco.mjtObj.mjOBJ_JOINT)
        spec.visual.global_.offwidth, spec.visual.global_.offheight = 1280, 960
        self.model = m = spec.compile()
        self.data = mujoco.MjData(m)
        jid = {name: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name) for name in JOINTS}
        missing = [name for name, j in jid.items() if j < 0]
        if missing:
            raise RuntimeError(f"Go1 URDF lacks joints {missing}")
        self.qpos_adr = {name: int(m.jnt_qposadr[j]) for name, j in jid.items()}
        self.dof_adr = {name: int(m.jnt_dofadr[j]) for name, j in jid.items()}
        self.all_q = np.array([self.qpos_adr[n] for n in JOINTS])
        self.driven_q = np.array([self.qpos_adr[n] for n in DRIVEN_JOINTS])
        self.driven_v = np.array([self.dof_adr[n] for n in DRIVEN_JOINTS])
        self.effort_nm = [float(JOINT_LIMITS[n].effort_nm) for n in DRIVEN_JOINTS]
        """Torque limits of the driven joints (URDF efforts), DRIVEN_JOINTS order."""
        self.root = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, ROOT_BODY)
        self.root_ipos = np.array(m.body_ipos[self.root])
        self.calf_bodies = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, f"{leg}_calf") for leg in LEGS]
        ground = np.array([m.geom_bodyid[g] == 0 for g in range(m.ngeom)])
        self._ground_geom = ground
        """Per geom: whether it is the ground or the terrain (static, in the world body)."""
        self._leg_of_geom = np.full(m.ngeom, -1)
        for k, body in enumerate(self.calf_bodies):
            self._leg_of_geom[np.asarray(m.geom_bodyid) == body] = k
        self._kinematics_current = False
        self._contacts: np.ndarray | None = np.zeros(4, bool)
        self._saved: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._next_handle = 0
        self.drawn: dict[str, tuple[np.ndarray, np.ndarray, tuple]] = {}
        """The visual-only meshes asked for by name (see :meth:`draw_mesh`)."""
        self._renderer = None
        self._closed = False
        mujoco.mj_forward(m, self.data)
        self._kinematics_current = True

    # ---------------------------------------------------------------- stepping
    def _fresh(self) -> mujoco.MjData:
        if not self._kinematics_current:
            mujoco.mj_kinematics(self.model, self.data)
            self._kinematics_current = True
        return self.data

    def place_standing(self, q0_rad: np.ndarray) -> None:
        """Driven joints at q0_rad (8,), abduction at 0, all at rest, the lowest foot on the ground."""
        d = self.data
        d.qvel[:] = 0.0
        d.qacc_warmstart[:] = 0.0
        d.qpos[self.driven_q] = np.asarray(q0_rad, float)
        for name in ABDUCTION_JOINTS:
            d.qpos[self.qpos_adr[name]] = 0.0
        self.set_base_pose([0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 1.0])
        feet = self.foot_positions()
        height = -float(np.min(feet[:, 2])) + FOOT_RADIUS_M + 0.002
        self.set_base_pose([0.0, 0.0, height], [0.0, 0.0, 0.0, 1.0])
        self._contacts = np.zeros(4, bool)

    def pd_step(self, targets_rad: list[float], kp_nm_per_rad: float, kd_nm_s_per_rad: float) -> list[float]:
        """One physics step (mj_step) with the torque PD tracking targets_rad (8, DRIVEN_JOINTS
        order), applied as generalized forces on the driven joints; the eight torques (N m)."""
        d = self.data
        q, dq = d.qpos[self.driven_q], d.qvel[self.driven_v]
        tau = []
        for qi, vi, target, e in zip(q.tolist(), dq.tolist(), targets_rad, self.effort_nm):
            v = kp_nm_per_rad * (target - qi) - kd_nm_s_per_rad * vi  # tau = kp (q* - q) - kd dq/dt, clipped
            tau.append(e if v > e else (-e if v < -e else v))
        d.qfrc_applied[self.driven_v] = tau
        mujoco.mj_step(self.model, d)
        self._kinematics_current = False
        self._contacts = None
        return tau

    def set_base_pose(self, position_m, quat_xyzw) -> None:
        """Put the trunk's centre of mass at position_m, its frame at orientation quat_xyzw
        (velocities and joints kept)."""
        d = self.data
        x, y, z, w = (float(v) for v in quat_xyzw)
        quat = np.array([w, x, y, z])
        rot = np.empty(9)
        mujoco.mju_quat2Mat(rot, quat)
        d.qpos[0:3] = np.asarray(position_m, float) - rot.reshape(3, 3) @ self.root_ipos
        d.qpos[3:7] = quat
        self._kinematics_current = False

    # ---------------------------------------------------------------- reading
    def ground_height_m(self, x_m: float, y_m: float) -> float:
        """Height of the ground (the terrain as built) at (x, y); 0.0 on flat ground."""
        if not (self._geometry.heightfields or self._geometry.boxes):
            return 0.0
        return terrain_height_m(self.terrain, x_m, y_m, self.terrain_seed)

    def base_pose(self) -> tuple[tuple, tuple]:
        """The trunk's centre of mass (x, y, z) in the world and its frame's orientation (xyzw)."""
        d = self._fresh()
        return tuple(float(v) for v in d.xipos[self.root]), _wxyz_to_xyzw(d.xquat[self.root])

    def base_velocity(self) -> tuple:
        """The trunk's linear velocity at its centre of mass (m/s, world)."""
        d = self._fresh()
        rot = d.xmat[self.root].reshape(3, 3)
        omega_world = rot @ d.qvel[3:6]  # free joint: angular velocity in the body frame
        v = d.qvel[0:3] + np.cross(omega_world, d.xipos[self.root] - d.xpos[self.root])
        return tuple(float(c) for c in v)

    def joint_angles(self) -> dict[str, float]:
        """Angles of the 12 revolute joints by URDF name (rad)."""
        q = self.data.qpos[self.all_q]
        return {name: float(v) for name, v in zip(JOINTS, q)}

    def foot_positions(self) -> np.ndarray:
        """Feet in the world (4, 3), legs in LEGS order: the calf frame's origin plus the calf length."""
        d = self._fresh()
        feet = np.empty((4, 3))
        for k, body in enumerate(self.calf_bodies):
            feet[k] = d.xpos[body] + d.xmat[body].reshape(3, 3) @ np.array([0.0, 0.0, -CALF_LENGTH_M])
        return feet

    def foot_contacts(self) -> np.ndarray:
        """Whether each lower leg (calf with its foot) touches the ground or the terrain, from the
        contacts of the last physics step."""
        if self._contacts is None:
            d = self.data
            contacts = np.zeros(4, bool)
            if d.ncon:
                geoms = np.asarray(d.contact.geom[: d.ncon])
                for a, b in ((geoms[:, 0], geoms[:, 1]), (geoms[:, 1], geoms[:, 0])):
                    legs = self._leg_of_geom[a][self._ground_geom[b]]
                    contacts[legs[legs >= 0]] = True
            self._contacts = contacts
        return self._contacts.copy()

    def robot_state(self, t_s: float, neuron_x: np.ndarray) -> RobotState:
        """A reading of the robot now, with the network's state neuron_x (8,) (copied)."""
        return read_state(self, t_s, neuron_x)

    # ------------------------------------------------------------- snapshots
    def save_state(self) -> int:
        """MuJoCo's integration state (mj_getState: time, qpos, qvel, act, warm start, controls,
        applied forces, ...) and the last step's foot contacts, kept in memory; a handle."""
        m, d = self.model, self.data
        state = np.empty(mujoco.mj_stateSize(m, _STATE))
        mujoco.mj_getState(m, d, state, _STATE)
        handle = self._next_handle
        self._next_handle += 1
        self._saved[handle] = (state, self.foot_contacts())
        return handle

    def restore_state(self, handle: int) -> None:
        """Back to a state saved in this world (mj_setState): stepping on is bit-identical."""
        state, contacts = self._saved[handle]
        mujoco.mj_setState(self.model, self.data, state, _STATE)
        self._contacts = contacts.copy()
        self._kinematics_current = False

    def drop_state(self, handle: int) -> None:
        """Free a saved state."""
        self._saved.pop(handle, None)

    # -------------------------------------------------------------- pictures
    def render_rgb(self, eye_m, target_m, up, fov_deg: float, near_far_m: tuple[float, float],
                   size_px: tuple[int, int]) -> np.ndarray:
        """One RGB frame (height, width, 3) uint8 (MuJoCo's offscreen renderer: :mod:`.render`)."""
        self._fresh()
        if self._renderer is None or self._renderer.size_px != tuple(size_px):
            if self._renderer is not None:
                self._renderer.close()
            self._renderer = render.CameraRenderer(self.model, tuple(size_px))
        return self._renderer.frame(self.data, eye_m, target_m, up, fov_deg, near_far_m, self.drawn)

    def draw_mesh(self, name: str, vertices_m: np.ndarray, indices: np.ndarray, rgba) -> bool:
        """A visual-only mesh, unless one named ``name`` is drawn already. MuJoCo cannot add a
        geom to a compiled model; the mesh is kept and drawn into each camera frame as
        triangles of the scene (:mod:`.render`), the physics never sees it."""
        if name in self.drawn:
            return False
        self.drawn[name] = (np.asarray(vertices_m, float).copy(), np.asarray(indices, int).copy(), tuple(rgba))
        return True

    # ------------------------------------------------------------------ life
    @property
    def closed(self) -> bool:
        return self._closed

    def close(self) -> None:
        """Free the renderer and the saved states (idempotent)."""
        if not self._closed:
            if self._renderer is not None:
                self._renderer.close()
                self._renderer = None
            self._saved.clear()
            self._closed = True

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass
