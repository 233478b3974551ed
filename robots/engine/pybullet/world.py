"""The PyBullet world of one Go1 (:class:`PyBulletWorld`, the PyBullet implementation of
:class:`robots.engine.protocol.PhysicsWorld`): the ground (flat, or a terrain of
robots.model.terrain on it), the robot from its URDF, its motors and what it reads.

:class:`PyBulletWorld` opens its own PyBullet client (``p.DIRECT``; its id goes to every call,
so several worlds can live in one process) and builds the world in it: gravity, the time step,
deterministic contact pairs, the ground, the terrain's bodies (:mod:`.terrain`), the Go1 with its
joint indices, torque control on the eight driven joints and hip abduction locked at 0 (paper
section "Physical simulation"). It places the robot standing, steps the torque PD on the driven
joints (:meth:`PyBulletWorld.pd_step`: one getJointStates, one setJointMotorControlArray and one
stepSimulation call) and reads it: base pose and velocity, joint angles, feet (positions,
contacts), all of it as a :class:`robots.engine.protocol.RobotState`. It saves and restores its
state in memory (saveState), renders a camera's frame and draws visual meshes (:mod:`.render`).
"""

from __future__ import annotations

import numpy as np

from ...model.assets import go1_urdf_path
from ...model.constants import (
    ABDUCTION_JOINTS,
    CALF_LENGTH_M,
    DRIVEN_JOINTS,
    FOOT_FRICTION,
    FOOT_RADIUS_M,
    GROUND_FRICTION,
    JOINT_LIMITS,
    JOINTS,
    LEGS,
)
from ...model.frames import rotation_matrix_xyzw
from ...model.terrain import terrain_geometry, terrain_height_m
from ..protocol import RobotState, WorldConfig, read_state
from . import render
from ._quiet import pybullet as p, quiet_fd
from .terrain import build_terrain


class PyBulletWorld:
    """Ground (with ``config.terrain`` built from ``config.seed``) and Go1 in a PyBullet client of
    its own (``client_id``), stepped by ``config.physics_dt_s``.

    ``robot`` is the Go1's body id; ``joint_index`` maps the URDF joint names to PyBullet's
    indices; ``all_joints``, ``driven`` and ``abduction`` are the indices of the 12 revolute joints
    (JOINTS order), of the 8 driven ones (DRIVEN_JOINTS order) and of the 4 hip abductions.
    """

    def __init__(self, config: WorldConfig):
        self.client_id = c = p.connect(p.DIRECT)
        """The PyBullet client (-1 once closed)."""
        gains, terrain, seed = config.gains, config.terrain, config.seed
        p.resetSimulation(physicsClientId=c)
        p.setGravity(0, 0, -9.81, physicsClientId=c)
        p.setTimeStep(config.physics_dt_s, physicsClientId=c)
        # Contact pairs in a fixed order: without it a run continued from restoreState
        # drifts from the original by about 1e-7 m within 0.4 s (measured); with it the
        # two are bit-identical (bullet3 saveRestoreStateTest sets it too).
        p.setPhysicsEngineParameter(deterministicOverlappingPairs=1, physicsClientId=c)
        plane = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=c)
        self.ground = p.createMultiBody(0, plane, physicsClientId=c)
        p.changeDynamics(self.ground, -1, lateralFriction=GROUND_FRICTION, physicsClientId=c)
        self.terrain, self.terrain_seed = terrain, seed
        self.terrain_bodies = build_terrain(c, terrain_geometry(terrain, seed))
        """Bodies of the terrain on the plane (robots.model.terrain; none for flat ground)."""
        self.drawn: dict[str, int] = {}
        """The visual-only meshes drawn in this world (a track's line) by name: their body ids."""
        flags = p.URDF_USE_INERTIA_FROM_FILE | p.URDF_MERGE_FIXED_LINKS | p.URDF_IGNORE_VISUAL_SHAPES
        with quiet_fd(1):  # Bullet prints every merged link to the C stdout
            self.robot = p.loadURDF(str(go1_urdf_path()), [0, 0, 0.4], flags=flags, physicsClientId=c)
        by_name = {}
        for j in range(p.getNumJoints(self.robot, physicsClientId=c)):
            info = p.getJointInfo(self.robot, j, physicsClientId=c)
            by_name[info[1].decode()] = j
        missing = [name for name in JOINTS if name not in by_name]
        if missing:
            raise RuntimeError(f"Go1 URDF lacks joints {missing}")
        self.joint_index = {name: by_name[name] for name in JOINTS}
        self.all_joints = [self.joint_index[n] for n in JOINTS]
        self.driven = [self.joint_index[n] for n in DRIVEN_JOINTS]
        self.abduction = [self.joint_index[n] for n in ABDUCTION_JOINTS]
        self.calf_links = [self.joint_index[f"{leg}_calf_joint"] for leg in LEGS]
        self.effort_nm = [float(JOINT_LIMITS[n].effort_nm) for n in DRIVEN_JOINTS]
        """Torque limits of the driven joints (URDF efforts), DRIVEN_JOINTS order."""
        # Free the driven joints from PyBullet's default velocity motors: torque control only.
        p.setJointMotorControlArray(
            self.robot, self.driven, p.VELOCITY_CONTROL, forces=[0.0] * 8, physicsClientId=c
        )
        # Hip abduction is locked at 0 (the paper locks it): Bullet's constraint motor,
        # limited to the URDF effort. Its stiffness depends on dt, which does not matter
        # for a lock.
        p.setJointMotorControlArray(
            self.robot, self.abduction, p.POSITION_CONTROL, targetPositions=[0.0] * 4,
            targetVelocities=[0.0] * 4, forces=[JOINT_LIMITS[n].effort_nm for n in ABDUCTION_JOINTS],
            positionGains=[gains.abduction_position_gain] * 4, velocityGains=[1.0] * 4, physicsClientId=c,
        )
        for link in range(-1, p.getNumJoints(self.robot, physicsClientId=c)):
            p.changeDynamics(self.robot, link, lateralFriction=FOOT_FRICTION, physicsClientId=c)

    def place_standing(self, q0_rad: np.ndarray) -> None:
        """Driven joints at q0_rad (8,), abduction at 0, all at rest, the lowest foot on the ground."""
        c = self.client_id
        for i, j in enumerate(self.driven):
            p.resetJointState(self.robot, j, q0_rad[i], 0.0, physicsClientId=c)
        for j in self.abduction:
            p.resetJointState(self.robot, j, 0.0, 0.0, physicsClientId=c)
        # Place the feet on the ground: the base COM sits above the hip axes by the leg's reach.
        p.resetBasePositionAndOrientation(self.robot, [0, 0, 0], [0, 0, 0, 1], physicsClientId=c)
        p.resetBaseVelocity(self.robot, [0, 0, 0], [0, 0, 0], physicsClientId=c)
        feet = self.foot_positions()
        height = -float(np.min(feet[:, 2])) + FOOT_RADIUS_M + 0.002
        p.resetBasePositionAndOrientation(self.robot, [0, 0, height], [0, 0, 0, 1], physicsClientId=c)

    def pd_step(self, targets_rad: list[float], kp_nm_per_rad: float, kd_nm_s_per_rad: float) -> list[float]:
        """One physics step with the torque PD tracking targets_rad (8, DRIVEN_JOINTS order): one
        getJointStates, one setJointMotorControlArray and one stepSimulation call. Returns the
        eight torques (N m)."""
        c, robot, driven = self.client_id, self.robot, self.driven
        tau = []
        for s, target, e in zip(p.getJointStates(robot, driven, physicsClientId=c), targets_rad, self.effort_nm):
            v = kp_nm_per_rad * (target - s[0]) - kd_nm_s_per_rad * s[1]  # tau = kp (q* - q) - kd dq/dt, clipped to the effort
            tau.append(e if v > e else (-e if v < -e else v))
        p.setJointMotorControlArray(robot, driven, p.TORQUE_CONTROL, forces=tau, physicsClientId=c)
        p.stepSimulation(physicsClientId=c)
        return tau

    def set_base_pose(self, position_m, quat_xyzw) -> None:
        """Put the trunk at position_m with orientation quat_xyzw (velocities and joints kept)."""
        p.resetBasePositionAndOrientation(self.robot, list(position_m), list(quat_xyzw), physicsClientId=self.client_id)

    def ground_height_m(self, x_m: float, y_m: float) -> float:
        """Height of the ground (the terrain as built) at (x, y); 0.0 on flat ground."""
        if not self.terrain_bodies:
            return 0.0
        return terrain_height_m(self.terrain, x_m, y_m, self.terrain_seed)

    def base_pose(self) -> tuple[tuple, tuple]:
        """The trunk's centre of mass (x, y, z) in the world and its orientation (xyzw)."""
        return p.getBasePositionAndOrientation(self.robot, physicsClientId=self.client_id)

    def base_velocity(self) -> tuple:
        """The trunk's linear velocity (m/s, world)."""
        return p.getBaseVelocity(self.robot, physicsClientId=self.client_id)[0]

    def joint_angles(self) -> dict[str, float]:
        """Angles of the 12 revolute joints by URDF name (rad)."""
        states = p.getJointStates(self.robot, self.all_joints, physicsClientId=self.client_id)
        return {name: float(s[0]) for name, s in zip(JOINTS, states)}

    def foot_positions(self) -> np.ndarray:
        """Feet in the world (4, 3), legs in LEGS order: the calf frame's origin plus the calf length."""
        c = self.client_id
        feet = np.empty((4, 3))
        for k, link in enumerate(self.calf_links):
            ls = p.getLinkState(self.robot, link, computeForwardKinematics=1, physicsClientId=c)
            frame_pos, frame_quat = ls[4], ls[5]  # URDF link frame (the calf's knee axis)
            rot = rotation_matrix_xyzw(frame_quat)  # bit-identical to p.getMatrixFromQuaternion
            feet[k] = np.array(frame_pos) + rot @ np.array([0.0, 0.0, -CALF_LENGTH_M])
        return feet

    def foot_contacts(self) -> np.ndarray:
        """Whether each lower leg (calf with its foot) touches the ground or the terrain, from the
        contact points of the last physics step."""
        c = self.client_id
        return np.array([
            any(len(p.getContactPoints(bodyA=self.robot, bodyB=body, linkIndexA=link, physicsClientId=c)) > 0
                for body in [self.ground, *self.terrain_bodies])
            for link in self.calf_links
        ])

    def robot_state(self, t_s: float, neuron_x: np.ndarray) -> RobotState:
        """A reading of the robot now, with the network's state neuron_x (8,) (copied)."""
        return read_state(self, t_s, neuron_x)

    # ------------------------------------------------------------- snapshots
    def save_state(self) -> int:
        """PyBullet's whole state, saved in memory (saveState); its id."""
        return p.saveState(physicsClientId=self.client_id)

    def restore_state(self, handle: int) -> None:
        """Back to a state saved in this world (restoreState)."""
        p.restoreState(stateId=handle, physicsClientId=self.client_id)

    def drop_state(self, handle: int) -> None:
        """Free a saved state (removeState)."""
        p.removeState(handle, physicsClientId=self.client_id)

    # -------------------------------------------------------------- pictures
    def render_rgb(self, eye_m, target_m, up, fov_deg: float, near_far_m: tuple[float, float],
                   size_px: tuple[int, int]) -> np.ndarray:
        """One RGB frame (height, width, 3) uint8 (TinyRenderer: :func:`.render.render_rgb`)."""
        return render.render_rgb(self.client_id, eye_m, target_m, up, fov_deg, near_far_m, size_px)

    def draw_mesh(self, name: str, vertices_m: np.ndarray, indices: np.ndarray, rgba) -> bool:
        """A visual-only mesh (:func:`.render.draw_mesh`), unless one named ``name`` is drawn already."""
        if name in self.drawn:
            return False
        self.drawn[name] = render.draw_mesh(self.client_id, vertices_m, indices, rgba)
        return True

    # ------------------------------------------------------------------ life
    @property
    def closed(self) -> bool:
        return self.client_id < 0

    def close(self) -> None:
        """Disconnect the client (idempotent)."""
        if self.client_id >= 0:
            try:
                p.disconnect(physicsClientId=self.client_id)
            except p.error:
                pass
            self.client_id = -1

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass
