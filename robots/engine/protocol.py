"""What the robot code needs of a physics engine: the :class:`PhysicsWorld` protocol, how a world
is built (:class:`WorldConfig`) and what it reads out at one instant (:class:`RobotState`).

A world holds one Go1 (from its URDF, :func:`robots.model.assets.go1_urdf_path`) on the ground
plane and a terrain (engine-neutral geometry, :func:`robots.model.terrain.terrain_geometry`),
steps it by ``physics_dt_s`` with joint torques from the PD on the eight driven joints, hip
abduction locked at 0 (paper section "Physical simulation"), and reads it. An engine is one
implementation of this protocol under ``robots/engine/<name>/`` (``robots.engine.ENGINES``);
nothing in the protocol names an engine's ids or constants. Quaternions are xyzw
(:mod:`robots.model.frames`); positions in m, angles in rad, all in the world frame.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, Sequence, runtime_checkable

import numpy as np

from ..model.constants import ControllerGains


@dataclass
class RobotState:
    """Snapshot of the robot and the network at ``t_s``."""

    t_s: float
    base_position_m: np.ndarray  # (3,), world, the trunk's centre of mass
    base_quat_xyzw: np.ndarray  # (4,), xyzw (robots.model.frames)
    joint_angles_rad: dict[str, float]  # all 12 revolute joints by URDF name
    foot_positions_m: np.ndarray  # (4, 3), world, legs in LEGS order (RL, RR, FR, FL)
    foot_contacts: np.ndarray  # (4,) bool, LEGS order: the engine reports a contact of the lower leg with the ground
    neuron_x: np.ndarray  # (8,), x_1..x_8


@dataclass(frozen=True)
class WorldConfig:
    """How a world is built: its physics step, the abduction lock's gain (of ``gains``) and the
    terrain (a name of robots.model.terrain.TERRAIN_NAMES, built with ``seed``)."""

    physics_dt_s: float
    gains: ControllerGains
    terrain: str = "flat"
    seed: int = 0


@runtime_checkable
class PhysicsWorld(Protocol):
    """One Go1 on the ground (and ``terrain``) in a physics engine; see the module's docstring."""

    terrain: str
    """The terrain built (robots.model.terrain.TERRAIN_NAMES)."""
    terrain_seed: int
    """The seed it was built with."""

    # ---------------------------------------------------------------- stepping
    def place_standing(self, q0_rad: np.ndarray) -> None:
        """Driven joints at q0_rad (8, DRIVEN_JOINTS order), abduction at 0, all at rest, the
        lowest foot on the ground."""

    def pd_step(self, targets_rad: list[float], kp_nm_per_rad: float, kd_nm_s_per_rad: float) -> list[float]:
        """One physics step of ``physics_dt_s`` with the torque PD tau = kp (q* - q) - kd dq/dt,
        clipped to each joint's effort, tracking targets_rad (8, DRIVEN_JOINTS order); the eight
        torques applied (N m)."""

    def set_base_pose(self, position_m: Sequence[float], quat_xyzw: Sequence[float]) -> None:
        """Put the trunk at position_m with orientation quat_xyzw (velocities and joints kept)."""

    # ---------------------------------------------------------------- reading
    def base_pose(self) -> tuple[tuple, tuple]:
        """The trunk's centre of mass (x, y, z) and its orientation (xyzw)."""

    def base_velocity(self) -> tuple:
        """The trunk's linear velocity (m/s)."""

    def joint_angles(self) -> dict[str, float]:
        """Angles of the 12 revolute joints by URDF name (rad), JOINTS order."""

    def foot_positions(self) -> np.ndarray:
        """Feet (4, 3), legs in LEGS order."""

    def foot_contacts(self) -> np.ndarray:
        """Whether each lower leg touches the ground or the terrain (4,) bool, LEGS order, from the last step."""

    def ground_height_m(self, x_m: float, y_m: float) -> float:
        """Height of the ground (the terrain as built) at (x, y)."""

    def robot_state(self, t_s: float, neuron_x: np.ndarray) -> RobotState:
        """A reading of the robot now, with the network's state neuron_x (8,) (copied)."""

    # ---------------------------------------------------------------- snapshots
    def save_state(self) -> object:
        """Save the engine's whole state in memory; a handle for :meth:`restore_state`."""

    def restore_state(self, handle: object) -> None:
        """Back to a state saved in this world: stepping on is bit-identical to the original."""

    def drop_state(self, handle: object) -> None:
        """Free a saved state."""

    # ---------------------------------------------------------------- pictures
    def render_rgb(self, eye_m: np.ndarray, target_m: np.ndarray, up: np.ndarray, fov_deg: float,
                   near_far_m: tuple[float, float], size_px: tuple[int, int]) -> np.ndarray:
        """One RGB frame (height, width, 3) uint8 of a camera at eye_m looking at target_m, ``up``
        its up direction, fov_deg its vertical field of view, size_px (width, height)."""

    def draw_mesh(self, name: str, vertices_m: np.ndarray, indices: np.ndarray,
                  rgba: tuple[float, float, float, float]) -> bool:
        """Draw a visual-only triangle mesh (vertices (n, 3), indices (3k,), counter-clockwise seen
        from its front) the physics does not see, unless one named ``name`` is drawn already;
        whether it was drawn now."""

    # ---------------------------------------------------------------- life
    @property
    def closed(self) -> bool:
        """Whether :meth:`close` was called."""

    def close(self) -> None:
        """Free the engine's resources (idempotent)."""


def read_state(world: PhysicsWorld, t_s: float, neuron_x: np.ndarray) -> RobotState:
    """A reading of ``world``'s robot now, with the network's state ``neuron_x`` (8,) (copied):
    the one way every engine's :meth:`PhysicsWorld.robot_state` reads it."""
    pos, quat = world.base_pose()
    return RobotState(
        t_s=t_s,
        base_position_m=np.array(pos),
        base_quat_xyzw=np.array(quat),
        joint_angles_rad=world.joint_angles(),
        foot_positions_m=world.foot_positions(),
        foot_contacts=world.foot_contacts(),
        neuron_x=np.asarray(neuron_x, float).copy(),
    )
