"""What a :class:`robots.sim.simulation.Go1Simulation` gives out at one instant: a reading of the robot and
the network (:class:`RobotState`) and a saved simulation to go back to (:class:`SimSnapshot`:
:func:`save`, :func:`restore`, :func:`drop`)."""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..engine.pybullet._quiet import quiet_fd

with quiet_fd(2):  # pybullet prints its build time to the C stderr on import
    import pybullet as p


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
    """Everything a :class:`robots.sim.simulation.Go1Simulation` needs to go on from ``t_s`` exactly as it
    would have: PyBullet's in-memory state (saveState, same client), and copies of the network
    (state, clock, transition status), the mapping's phase tracker, the metrics and the trace."""

    t_s: float
    bullet_state_id: int
    client_id: int
    fields: dict


def save(client_id: int, t_s: float, owner: object, field_names: Sequence[str]) -> SimSnapshot:
    """PyBullet's state of client_id (saveState) and deep copies of owner's fields, at t_s."""
    state_id = p.saveState(physicsClientId=client_id)
    fields = {name: copy.deepcopy(getattr(owner, name)) for name in field_names}
    return SimSnapshot(t_s, state_id, client_id, fields)


def restore(client_id: int, snap: SimSnapshot, owner: object) -> None:
    """Back to snap in client_id: PyBullet's state, and fresh deep copies of the fields into owner."""
    if snap.client_id != client_id:
        raise ValueError("snapshot belongs to another simulation (PyBullet client)")
    p.restoreState(stateId=snap.bullet_state_id, physicsClientId=client_id)
    for name, value in snap.fields.items():
        setattr(owner, name, copy.deepcopy(value))


def drop(client_id: int, snap: SimSnapshot) -> None:
    """Free PyBullet's memory of a snapshot of client_id (nothing for another client's)."""
    if snap.client_id == client_id:
        p.removeState(snap.bullet_state_id, physicsClientId=client_id)
