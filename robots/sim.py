"""The Go1 in PyBullet driven by the eight-neuron network (paper section "Physical simulation").

One :class:`Go1Simulation` owns one PyBullet client (``p.DIRECT``; its id goes to
every call, so several simulations can live in one process) and one network. The
network integrates at its own dt (1e-4 s) in chunks of up to 50 ms and is read at every
physics step (1 ms by default); the mapping turns each chunk's neuron signals into joint
targets at once, and a torque PD loop (:class:`robots.constants.ControllerGains`) tracks
them, one getJointStates and one setJointMotorControlArray call per physics step. Hip
abduction is locked at 0 by PyBullet's POSITION_CONTROL motor. :meth:`Go1Simulation.snapshot`
and :meth:`Go1Simulation.restore` save and restore the whole simulation.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass

import numpy as np

from ._quiet import quiet_fd

with quiet_fd(2):  # pybullet prints its build time to the C stderr on import
    import pybullet as p

from cpg.constants import DEFAULT_DT_S

from .assets import go1_urdf_path
from .constants import (
    ABDUCTION_JOINTS,
    CALF_LENGTH_M,
    DEFAULT_GAINS,
    DRIVEN_JOINTS,
    FOOT_FRICTION,
    FOOT_RADIUS_M,
    GROUND_FRICTION,
    JOINT_LIMITS,
    JOINTS,
    LEGS,
    MAPPING_NAMES,
    STAND_POSE_RAD,
    check_mapping,
    GAITS_AND_STAND,
    ControllerGains,
)
from .frames import roll_pitch_yaw_xyzw
from .kinematics import forward
from .ring import RingBuffer
from .mappings import (
    VELOCITY_RAD_PER_S,
    JointMapping,
    NonFiniteTargetError,
    make_mapping,
    mapping_targets,
)
from .metrics import MetricsRecorder

from cpg.live import LiveNetwork

START_RAMP_S = 1.0
"""Joint targets blend from the standing pose to the mapped neuron signals over this time
(raised cosine), so the network's start-up transient (x_1 = 1 at t = 0, Table "initial
state") does not throw the robot over."""
CHUNK_S = 0.05
"""Network span integrated per call inside :meth:`Go1Simulation.advance` (the result does not depend on it)."""


class SimulationBlowUpError(FloatingPointError):
    """The physics produced non-finite or absurd values; samples recorded so far are kept."""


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
    """Everything a :class:`Go1Simulation` needs to go on from ``t_s`` exactly as it would have:
    PyBullet's in-memory state (saveState, same client), and copies of the network (state,
    clock, transition status), the mapping's phase tracker, the metrics and the trace."""

    t_s: float
    bullet_state_id: int
    client_id: int
    fields: dict


_SNAPSHOT_FIELDS = (
    "network", "_mapper", "mapping", "metrics", "standing", "_step_count", "_targets", "_x_now",
    "_trace", "error",
)


TRACE_COLUMNS = ("t_s",) + tuple(f"x{i}" for i in range(1, 9))
"""Columns of the neuron trace: time, then x_1..x_8."""


def _make_network(gait: str, dt_s: float) -> LiveNetwork:
    return LiveNetwork(gait=gait, dt_s=dt_s)


@dataclass(frozen=True)
class SimConfig:
    """How a :class:`Go1Simulation` runs (validated): rates, controller, recordings."""

    physics_hz: float = 1000.0
    """PyBullet steps per second, [100, 20000]."""
    cpg_dt_s: float = DEFAULT_DT_S
    """The network's RK4 step; must divide the physics step into whole steps."""
    seed: int = 0
    gains: ControllerGains = DEFAULT_GAINS
    sample_period_s: float = 0.01
    """Metrics are sampled this often (robots.metrics)."""
    metrics_capacity: int = 60_000
    trace_s: float = 4.0
    """Length of the neuron trace kept (one sample per physics step)."""
    start_ramp_s: float = START_RAMP_S

    def __post_init__(self) -> None:
        if not (math.isfinite(self.physics_hz) and 100.0 <= self.physics_hz <= 20_000.0):
            raise ValueError(f"physics_hz = {self.physics_hz}: allowed range is [100, 20000]")
        steps = (1.0 / self.physics_hz) / self.cpg_dt_s
        if not (math.isfinite(steps) and steps >= 1.0 - 1e-9 and abs(steps - round(steps)) < 1e-6):
            raise ValueError(
                f"cpg_dt_s = {self.cpg_dt_s}: must divide the physics step 1/{self.physics_hz} s into whole steps"
            )
        if not (math.isfinite(self.start_ramp_s) and self.start_ramp_s >= 0):
            raise ValueError(f"start_ramp_s = {self.start_ramp_s}: must be >= 0")
        if not (math.isfinite(self.trace_s) and self.trace_s > 0):
            raise ValueError(f"trace_s = {self.trace_s}: must be a finite number > 0")


class Go1Simulation:
    """A Go1 on flat ground whose thigh and calf joints follow the neurons through a mapping.

    ``gait`` is one of the five gaits or ``"stand"`` (targets held at the standing pose
    while the network runs the walk). ``mapping`` is ``"linear"`` (eq. (eq.mapping)),
    ``"fitted"`` (the mapping-function library) or ``"top_layer"`` (hip neurons and foot
    trajectories through inverse kinematics).
    """

    def __init__(
        self,
        gait: str = "walk",
        mapping: str = "linear",
        config: SimConfig = SimConfig(),
        network: LiveNetwork | None = None,
    ):
        if gait not in GAITS_AND_STAND:
            raise ValueError(f"gait {gait!r}: allowed are {', '.join(GAITS_AND_STAND)}")
        check_mapping(mapping)
        if not isinstance(config, SimConfig):
            raise ValueError(f"config {config!r}: give a robots.sim.SimConfig")
        self.config = config
        self.physics_hz = float(config.physics_hz)
        self.physics_dt_s = 1.0 / self.physics_hz
        self.cpg_steps_per_physics_step = int(round((1.0 / config.physics_hz) / config.cpg_dt_s))
        self.cpg_dt_s = float(config.cpg_dt_s)
        self.seed = int(config.seed)
        self.gains = config.gains
        self.standing = gait == "stand"
        self.start_ramp_s = float(config.start_ramp_s)
        sample_period_s, metrics_capacity, trace_s = config.sample_period_s, config.metrics_capacity, config.trace_s
        self.network = network if network is not None else _make_network(
            "walk" if self.standing else gait, self.cpg_dt_s
        )
        self.mapping = mapping
        self._mapper = make_mapping(mapping)
        self.metrics = MetricsRecorder(sample_period_s, metrics_capacity)
        self._sample_every = max(1, int(round(sample_period_s * self.physics_hz)))
        self._chunk_steps = max(1, int(round(CHUNK_S * self.physics_hz)))
        trace_len = max(2, int(round(trace_s * self.physics_hz)))
        self._trace = RingBuffer(TRACE_COLUMNS, trace_len)
        self.error: str | None = None
        self.torque_log: list | None = None
        """Set to a list to collect the eight PD torques (N m) of every physics step (bench replay)."""
        self._client = p.connect(p.DIRECT)
        self._build_world()
        self._reset_robot()

    # ------------------------------------------------------------------ world
    def _build_world(self) -> None:
        c = self._client
        p.resetSimulation(physicsClientId=c)
        p.setGravity(0, 0, -9.81, physicsClientId=c)
        p.setTimeStep(self.physics_dt_s, physicsClientId=c)
        # Contact pairs in a fixed order: without it a run continued from restoreState
        # drifts from the original by about 1e-7 m within 0.4 s (measured); with it the
        # two are bit-identical (bullet3 saveRestoreStateTest sets it too).
        p.setPhysicsEngineParameter(deterministicOverlappingPairs=1, physicsClientId=c)
        plane = p.createCollisionShape(p.GEOM_PLANE, physicsClientId=c)
        self._ground = p.createMultiBody(0, plane, physicsClientId=c)
        p.changeDynamics(self._ground, -1, lateralFriction=GROUND_FRICTION, physicsClientId=c)
        flags = p.URDF_USE_INERTIA_FROM_FILE | p.URDF_MERGE_FIXED_LINKS | p.URDF_IGNORE_VISUAL_SHAPES
        with quiet_fd(1):  # Bullet prints every merged link to the C stdout
            self._robot = p.loadURDF(str(go1_urdf_path()), [0, 0, 0.4], flags=flags, physicsClientId=c)
        by_name = {}
        for j in range(p.getNumJoints(self._robot, physicsClientId=c)):
            info = p.getJointInfo(self._robot, j, physicsClientId=c)
            by_name[info[1].decode()] = j
        missing = [name for name in JOINTS if name not in by_name]
        if missing:
            raise RuntimeError(f"Go1 URDF lacks joints {missing}")
        self.joint_index = {name: by_name[name] for name in JOINTS}
        self._all = [self.joint_index[n] for n in JOINTS]
        self._driven = [self.joint_index[n] for n in DRIVEN_JOINTS]
        self._abduction = [self.joint_index[n] for n in ABDUCTION_JOINTS]
        self._control = self._driven + self._abduction
        self._calf_links = [self.joint_index[f"{leg}_calf_joint"] for leg in LEGS]
        self._effort = np.array([JOINT_LIMITS[n].effort_nm for n in DRIVEN_JOINTS])
        g = self.gains
        self._kp_scalar = float(g.kp_nm_per_rad)
        self._kd_scalar = float(g.kd_nm_s_per_rad)
        self._effort_list = [float(e) for e in self._effort]
        self._max_step = VELOCITY_RAD_PER_S * self.physics_dt_s
        self._stand = self._stand_targets()
        # Free the driven joints from PyBullet's default velocity motors: torque control only.
        p.setJointMotorControlArray(
            self._robot, self._driven, p.VELOCITY_CONTROL, forces=[0.0] * 8, physicsClientId=c
        )
        # Hip abduction is locked at 0 (the paper locks it): Bullet's constraint motor,
        # limited to the URDF effort. Its stiffness depends on dt, which does not matter
        # for a lock.
        p.setJointMotorControlArray(
            self._robot, self._abduction, p.POSITION_CONTROL, targetPositions=[0.0] * 4,
            targetVelocities=[0.0] * 4, forces=[JOINT_LIMITS[n].effort_nm for n in ABDUCTION_JOINTS],
            positionGains=[g.abduction_position_gain] * 4, velocityGains=[1.0] * 4, physicsClientId=c,
        )
        for link in range(-1, p.getNumJoints(self._robot, physicsClientId=c)):
            p.changeDynamics(self._robot, link, lateralFriction=FOOT_FRICTION, physicsClientId=c)

    def _stand_targets(self) -> np.ndarray:
        return np.array([STAND_POSE_RAD["thigh"]] * 4 + [STAND_POSE_RAD["calf"]] * 4)

    def _reset_robot(self) -> None:
        c = self._client
        q0 = self._stand_targets()
        for i, j in enumerate(self._driven):
            p.resetJointState(self._robot, j, q0[i], 0.0, physicsClientId=c)
        for j in self._abduction:
            p.resetJointState(self._robot, j, 0.0, 0.0, physicsClientId=c)
        # Place the feet on the ground: the base COM sits above the hip axes by the leg's reach.
        foot_z = forward(q0[0], q0[4])[1]
        p.resetBasePositionAndOrientation(self._robot, [0, 0, 0], [0, 0, 0, 1], physicsClientId=c)
        p.resetBaseVelocity(self._robot, [0, 0, 0], [0, 0, 0], physicsClientId=c)
        feet = self._foot_positions()
        height = -float(np.min(feet[:, 2])) + FOOT_RADIUS_M + 0.002
        del foot_z
        p.resetBasePositionAndOrientation(self._robot, [0, 0, height], [0, 0, 0, 1], physicsClientId=c)
        self._step_count = 0
        self._targets = q0.copy()
        self._x_now = np.asarray(self.network.x, float).copy()
        self._trace.clear()
        self._mapper.reset()
        self.metrics.clear()
        self.error = None
        self._sample()

    # ---------------------------------------------------------------- control
    @property
    def t_s(self) -> float:
        return self._step_count * self.physics_dt_s

    @property
    def step_count(self) -> int:
        """Physics steps taken since t = 0."""
        return self._step_count

    def set_mapping(self, name) -> None:
        """Switch the mapping: a name of MAPPING_NAMES, or a :class:`robots.mappings.JointMapping`."""
        if isinstance(name, str):
            self._mapper = make_mapping(check_mapping(name))
            self.mapping = name
        else:
            if not isinstance(name, JointMapping):
                raise ValueError(f"mapping {name!r}: give one of {', '.join(MAPPING_NAMES)} or a "
                                 "robots.mappings.JointMapping (e.g. a PerSampleMapping)")
            self._mapper = name
            self.mapping = str(name.name)

    def _chunk_targets(self, xs: np.ndarray, gait: str, first_step: int) -> tuple[np.ndarray, str | None]:
        """Joint targets (k, 8) for the physics steps first_step, first_step + 1, ... whose
        network states are xs (m, 8), and an error message if row k (k < m) was not finite."""
        m = xs.shape[0]
        t_s = (first_step + np.arange(m)) * self.physics_dt_s
        stand = self._stand
        if self.standing:
            raw = np.broadcast_to(stand, (m, 8))
        else:
            raw = mapping_targets(self._mapper, xs, gait, t_s)
            ramp = t_s < self.start_ramp_s
            if ramp.any():  # soft start from the standing pose (raised cosine)
                w = 0.5 - 0.5 * np.cos(np.pi * t_s[ramp] / self.start_ramp_s)
                raw = raw.copy()
                raw[ramp] = stand + w[:, None] * (raw[ramp] - stand)
        error = None
        finite = np.isfinite(raw).all(axis=1)
        if not finite.all():
            k = int(np.argmin(finite))
            bad = [f"neuron {i + 1} ({DRIVEN_JOINTS[i]}) = {raw[k, i]!r}" for i in np.flatnonzero(~np.isfinite(raw[k]))]
            error = f"t = {t_s[k]:.4f} s: non-finite joint target: {', '.join(bad)}"
            raw = raw[:k]
        # No jump beyond what the joint's velocity limit allows in one physics step:
        # a target more than max_step from the previous one moves by max_step toward it.
        max_step = self._max_step
        prev = self._targets
        if raw.shape[0] == 0 or np.all(np.abs(np.diff(raw, axis=0, prepend=prev[None])) <= max_step):
            return np.array(raw), error
        out = np.empty_like(raw)
        for k in range(raw.shape[0]):
            step = raw[k] - prev
            prev = np.where(np.abs(step) <= max_step, raw[k], prev + np.clip(step, -max_step, max_step))
            out[k] = prev
        return out, error

    def _running_gait(self) -> str:
        return self.network.gait

    def advance(self, span_s: float) -> None:
        """Advance network and physics together by span_s (rounded to whole physics steps).

        Raises :class:`NonFiniteTargetError` or :class:`SimulationBlowUpError` after
        recording every sample up to the failure (``self.error`` holds the message).
        The result does not depend on how a span is split into calls.
        """
        if not math.isfinite(span_s) or span_s < 0:
            raise ValueError(f"span = {span_s!r} s: must be a finite number >= 0")
        if self.error is not None:
            raise SimulationBlowUpError(f"run stopped earlier: {self.error}")
        n = int(round(span_s * self.physics_hz))
        done = 0
        while done < n:
            # The network is open loop: integrating it over a chunk first, at its own dt,
            # and reading its state at every physics step gives the same numbers as
            # alternating one physics step and one network span. An idle network keeps its
            # gait over the chunk (only a command changes it); while a transition waits or
            # pulses, chunks are one physics step, so the mapping follows the gait in effect
            # at each step.
            idle = self.network.status == "idle"
            chunk = min(n - done, self._chunk_steps if idle else 1)
            gait = self._running_gait()
            first_step = self._step_count
            _, x_rec = self.network.advance(chunk * self.physics_dt_s, record_every=self.cpg_steps_per_physics_step)
            xs = np.concatenate([self._x_now[None], x_rec[:-1]], axis=0)
            targets, error = self._chunk_targets(xs, gait, first_step)
            self._step_physics(targets)
            if error is not None:
                self.error = error
                raise NonFiniteTargetError(error)
            self._x_now = np.array(x_rec[-1], float)
            self._push_trace(x_rec)
            done += chunk

    def _step_physics(self, targets: np.ndarray) -> None:
        """One physics step per row of targets (k, 8): torque PD on the driven joints (one
        getJointStates and one setJointMotorControlArray call per step), metrics every
        ``sample_period_s``."""
        if targets.shape[0] == 0:
            return
        c, robot, driven = self._client, self._robot, self._driven
        get_states, set_motors, step = p.getJointStates, p.setJointMotorControlArray, p.stepSimulation
        torque_control = p.TORQUE_CONTROL
        kp, kd, effort = self._kp_scalar, self._kd_scalar, self._effort_list
        every = self._sample_every
        for k, row in enumerate(targets.tolist()):
            tau = []
            for s, target, e in zip(get_states(robot, driven, physicsClientId=c), row, effort):
                v = kp * (target - s[0]) - kd * s[1]  # tau = kp (q* - q) - kd dq/dt, clipped to the effort
                tau.append(e if v > e else (-e if v < -e else v))
            set_motors(robot, driven, torque_control, forces=tau, physicsClientId=c)
            if self.torque_log is not None:
                self.torque_log.append(tau)
            step(physicsClientId=c)
            self._step_count += 1
            if self._step_count % every == 0:
                self._targets = targets[k].copy()
                self._sample()
        self._targets = targets[-1].copy()

    def _push_trace(self, x_rec: np.ndarray) -> None:
        m = x_rec.shape[0]
        t = self.t_s - self.physics_dt_s * np.arange(m - 1, -1, -1)
        self._trace.append(np.column_stack([t, x_rec]))

    def neuron_trace(self) -> tuple[np.ndarray, np.ndarray]:
        """The last ``trace_s`` seconds of the neurons, one sample per physics step: t (m,), x (m, 8)."""
        rows = self._trace.snapshot()
        return rows[:, 0], rows[:, 1:]

    def _sample(self) -> None:
        c = self._client
        pos, quat = p.getBasePositionAndOrientation(self._robot, physicsClientId=c)
        vel, _ = p.getBaseVelocity(self._robot, physicsClientId=c)
        roll, pitch, yaw = roll_pitch_yaw_xyzw(quat)
        forward_speed = vel[0] * math.cos(yaw) + vel[1] * math.sin(yaw)
        values = (*pos, *vel, roll, pitch)
        if not all(math.isfinite(v) for v in values) or max(abs(v) for v in vel) > 50.0 or abs(pos[2]) > 50.0:
            self.metrics.record(self.t_s, float("nan"), float("nan"), roll, pitch, yaw, pos[0], pos[1])
            self.error = f"t = {self.t_s:.4f} s: simulation blew up (base position {pos}, velocity {vel})"
            raise SimulationBlowUpError(self.error)
        self.metrics.record(self.t_s, forward_speed, pos[2], roll, pitch, yaw, pos[0], pos[1])

    # ------------------------------------------------------------------ state
    def fallen(self) -> bool:
        return self.metrics.fall_time_s is not None

    def _foot_positions(self) -> np.ndarray:
        c = self._client
        feet = np.empty((4, 3))
        for k, link in enumerate(self._calf_links):
            ls = p.getLinkState(self._robot, link, computeForwardKinematics=1, physicsClientId=c)
            frame_pos, frame_quat = ls[4], ls[5]  # URDF link frame (the calf's knee axis)
            rot = np.array(p.getMatrixFromQuaternion(frame_quat, physicsClientId=c)).reshape(3, 3)
            feet[k] = np.array(frame_pos) + rot @ np.array([0.0, 0.0, -CALF_LENGTH_M])
        return feet

    def _foot_contacts(self) -> np.ndarray:
        """Whether each lower leg (calf with its foot) touches the ground, from the contact
        points of the last physics step."""
        c = self._client
        return np.array([
            len(p.getContactPoints(bodyA=self._robot, bodyB=self._ground, linkIndexA=link, physicsClientId=c)) > 0
            for link in self._calf_links
        ])

    def state(self) -> RobotState:
        c = self._client
        pos, quat = p.getBasePositionAndOrientation(self._robot, physicsClientId=c)
        states = p.getJointStates(self._robot, self._all, physicsClientId=c)
        return RobotState(
            t_s=self.t_s,
            base_position_m=np.array(pos),
            base_quat_xyzw=np.array(quat),
            joint_angles_rad={name: float(s[0]) for name, s in zip(JOINTS, states)},
            foot_positions_m=self._foot_positions(),
            foot_contacts=self._foot_contacts(),
            neuron_x=np.asarray(self.network.x, float).copy(),
        )

    @property
    def joint_targets_rad(self) -> dict[str, float]:
        """The current targets of the eight driven joints."""
        return {name: float(v) for name, v in zip(DRIVEN_JOINTS, self._targets)}

    def snapshot(self) -> SimSnapshot:
        """Save the whole simulation now; :meth:`restore` goes back to it (as often as wanted)."""
        state_id = p.saveState(physicsClientId=self._client)
        fields = {name: copy.deepcopy(getattr(self, name)) for name in _SNAPSHOT_FIELDS}
        return SimSnapshot(self.t_s, state_id, self._client, fields)

    def restore(self, snap: SimSnapshot) -> None:
        """Back to a snapshot of this simulation: the run goes on bit-identically to the original."""
        if snap.client_id != self._client:
            raise ValueError("snapshot belongs to another simulation (PyBullet client)")
        p.restoreState(stateId=snap.bullet_state_id, physicsClientId=self._client)
        for name, value in snap.fields.items():
            setattr(self, name, copy.deepcopy(value))

    def drop(self, snap: SimSnapshot) -> None:
        """Free PyBullet's memory of a snapshot."""
        if snap.client_id == self._client:
            p.removeState(snap.bullet_state_id, physicsClientId=self._client)

    def reset(self, gait: str | None = None) -> None:
        """Back to t = 0, standing pose, network at its initial state (optionally a new gait)."""
        if gait is not None and gait not in GAITS_AND_STAND:
            raise ValueError(f"gait {gait!r}: allowed are {', '.join(GAITS_AND_STAND)}")
        if gait is not None:
            self.standing = gait == "stand"
        self.network.reset("walk" if gait == "stand" else gait)
        self._reset_robot()

    def close(self) -> None:
        if self._client is not None and self._client >= 0:
            try:
                p.disconnect(physicsClientId=self._client)
            except p.error:
                pass
            self._client = -1

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass

    @property
    def client_id(self) -> int:
        return self._client
