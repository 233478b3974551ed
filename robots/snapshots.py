"""What a :class:`robots.sim.Go1Simulation` gives out at one instant: a reading of the robot and
the network (:class:`RobotState`) and a saved simulation to go back to (:class:`SimSnapshot`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class RobotState:
    """Snapshot of the robot and the network at ``t_s``."""

    t_s: float
    base_position_m: np.ndarray  # (3,), world, the trunk's centre of mass
    base_quat_xyzw: np.ndarray  # (4,), PyBullet order
    joint_angles_rad: dict[str, float]  # all 12 revolute joints by URDF name
    foot_positions_m: np.ndarray  # (4, 3), world, legs in LEGS order (RL, RR, FR, FL)
    foot_contacts: np.ndarray  # (4,) bool, LEGS order: PyBullet reports a contact of the lower leg with the ground
    neuron_x: np.ndarray  # (8,), x_1..x_8


@dataclass
class SimSnapshot:
    """Everything a :class:`robots.sim.Go1Simulation` needs to go on from ``t_s`` exactly as it
    would have: PyBullet's in-memory state (saveState, same client), and copies of the network
    (state, clock, transition status), the mapping's phase tracker, the metrics and the trace."""

    t_s: float
    bullet_state_id: int
    client_id: int
    fields: dict
