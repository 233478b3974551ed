"""The Go1 in a physics engine driven by the eight-neuron network (paper section "Physical simulation").

One :class:`Go1Simulation` owns one physics world (:class:`robots.engine.PhysicsWorld`, opened
in ``SimConfig.engine`` by :func:`robots.engine.open_world`; several simulations can live in
one process) and one network. The network integrates at its own dt (1e-4 s) in chunks of up
to 50 ms and is read at every physics step (1 ms by default); the mapping turns each chunk's
neuron signals into joint targets at once (:mod:`robots.mapping.control`), and a torque PD loop
(:class:`robots.model.constants.ControllerGains`, :meth:`robots.engine.PhysicsWorld.pd_step`) tracks
them, one physics step per PD step. The world -- ground, robot, motors, hip abduction locked
at 0, and what it reads -- is the engine's; the samples and the neuron trace are
recorded by :mod:`robots.sim.metrics`. :meth:`Go1Simulation.snapshot` and
:meth:`Go1Simulation.restore` save and restore the whole simulation (:mod:`robots.sim.snapshots`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cpg.paper import DEFAULT_DT_S
from cpg.transitions import LiveNetwork

from ..model.constants import (
    DEFAULT_GAINS,
    DRIVEN_JOINTS,
    MAPPING_NAMES,
    STEERING_SIDE,
    check_mapping,
    GAITS_AND_STAND,
    ControllerGains,
)
from ..mapping.control import START_RAMP_S, mapped_targets, rate_limited, stand_targets
from ..mapping.mappings import (
    VELOCITY_RAD_PER_S,
    JointMapping,
    NonFiniteTargetError,
    make_mapping,
)
from . import snapshots
from .metrics import TRACE_COLUMNS, MetricsRecorder, NeuronTrace, NeuronTraceRecorder  # noqa: F401 (their home: metrics)
from .snapshots import RobotState, SimSnapshot
from .steering import Steering, check_turn
from ..model.terrain import check_terrain
from ..engine import DEFAULT_ENGINE, PhysicsWorld, WorldConfig, check_engine, open_world

CHUNK_S = 0.05
"""Network span integrated per call inside :meth:`Go1Simulation.advance` (the result does not depend on it)."""


class SimulationBlowUpError(FloatingPointError):
    """The physics produced non-finite or absurd values; samples recorded so far are kept."""


_SNAPSHOT_FIELDS = (
    "network", "_mapper", "mapping", "metrics", "standing", "_step_count", "_targets", "_x_now",
    "_trace", "error", "steering",
)


@dataclass(frozen=True)
class SimConfig:
    """How a :class:`Go1Simulation` runs (validated): rates, controller, recordings."""

    physics_hz: float = 1000.0
    """Physics steps per second, [100, 20000]."""
    cpg_dt_s: float = DEFAULT_DT_S
    """The network's RK4 step; must divide the physics step into whole steps."""
    seed: int = 0
    gains: ControllerGains = DEFAULT_GAINS
    sample_period_s: float = 0.01
    """Metrics are sampled this often (robots.sim.metrics)."""
    metrics_capacity: int = 60_000
    trace_s: float = 4.0
    """Length of the neuron trace kept (one sample per physics step)."""
    start_ramp_s: float = START_RAMP_S
    engine: str = DEFAULT_ENGINE
    """The physics engine, one of robots.engine.ENGINES."""

    def __post_init__(self) -> None:
        check_engine(self.engine)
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
    trajectories through inverse kinematics). ``terrain``: one of robots.model.terrain.TERRAIN_NAMES,
    built with ``config.seed``.
    """

    def __init__(
        self,
        gait: str = "walk",
        mapping: str = "linear",
        config: SimConfig = SimConfig(),
        network: LiveNetwork | None = None,
        terrain: str = "flat",
    ):
        if gait not in GAITS_AND_STAND:
            raise ValueError(f"gait {gait!r}: allowed are {', '.join(GAITS_AND_STAND)}")
        check_mapping(mapping)
        check_terrain(terrain)
        if not isinstance(config, SimConfig):
            raise ValueError(f"config {config!r}: give a robots.sim.simulation.SimConfig")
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
        self.network = network if network is not None else LiveNetwork(
            gait="walk" if self.standing else gait, dt_s=self.cpg_dt_s
        )
        self.mapping = mapping
        self._mapper = make_mapping(mapping)
        self.metrics = MetricsRecorder(sample_period_s, metrics_capacity)
        self._sample_every = max(1, int(round(sample_period_s * self.physics_hz)))
        self._chunk_steps = max(1, int(round(CHUNK_S * self.physics_hz)))
        trace_len = max(2, int(round(trace_s * self.physics_hz)))
        self._trace = NeuronTraceRecorder(trace_len)
        self.error: str | None = None
        self.steering: Steering | None = None
        """Side ratios scaling the legs' excursion (robots.sim.steering); None: off, targets as mapped."""
        self.torque_log: list | None = None
        """Set to a list to collect the eight PD torques (N m) of every physics step (bench replay,
        robots.features.reflex)."""
        self.world: PhysicsWorld = open_world(
            config.engine, WorldConfig(self.physics_dt_s, self.gains, terrain, self.seed))
        self._max_step = VELOCITY_RAD_PER_S * self.physics_dt_s
        self._reset_robot()

    def _reset_robot(self) -> None:
        q0 = stand_targets()
        self.world.place_standing(q0)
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
        """Switch the mapping: a name of MAPPING_NAMES, or a :class:`robots.mapping.mappings.JointMapping`.
        A turn in force keeps its direction (the sides swap where STEERING_SIDE differs)."""
        self._set_mapper(name)
        if self.steering is not None:
            self.steering.set_side(self._steering_side())

    def _set_mapper(self, name) -> None:
        if isinstance(name, str):
            self._mapper = make_mapping(check_mapping(name))
            self.mapping = name
        else:
            if not isinstance(name, JointMapping):
                raise ValueError(f"mapping {name!r}: give one of {', '.join(MAPPING_NAMES)} or a "
                                 "robots.mapping.mappings.JointMapping (e.g. a PerSampleMapping)")
            self._mapper = name
            self.mapping = str(name.name)

    def set_steering(self, turn: float | None) -> None:
        """Steer: turn in [-1, 1], positive to the left (robots.sim.steering.Steering.set_turn, on the
        side robots.model.constants.STEERING_SIDE names for the mapping), taking effect over its
        smoothing window; None switches steering off at once."""
        if turn is None:
            self.steering = None
            return
        turn = check_turn(turn)
        if self.steering is None:
            self.steering = Steering(self.physics_dt_s, side=self._steering_side())
        self.steering.set_turn(turn)

    def _steering_side(self) -> int:
        """STEERING_SIDE of the mapping; a custom JointMapping steers as the fitted one does."""
        return STEERING_SIDE.get(self.mapping, STEERING_SIDE["fitted"])

    def _chunk_targets(self, xs: np.ndarray, gait: str, first_step: int) -> tuple[np.ndarray, str | None]:
        """Joint targets (k, 8) for the physics steps first_step, first_step + 1, ... whose
        network states are xs (m, 8), and an error message if row k (k < m) was not finite."""
        t_s = (first_step + np.arange(xs.shape[0])) * self.physics_dt_s
        raw, error = mapped_targets(self._mapper, xs, gait, t_s, self.start_ramp_s, self.standing)
        if self.steering is not None:  # issue 13: each side's excursion scaled by its ratio
            raw = self.steering.scaled(raw, stand_targets())
        return rate_limited(raw, self._targets, self._max_step), error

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
            gait = self.network.gait
            first_step = self._step_count
            _, rec = self.network.advance(chunk * self.physics_dt_s, record_every=self.cpg_steps_per_physics_step,
                                          record_f_x1=True)
            x_rec = rec[:, :8]
            xs = np.concatenate([self._x_now[None], x_rec[:-1]], axis=0)
            targets, error = self._chunk_targets(xs, gait, first_step)
            self._step_physics(targets)
            if error is not None:
                self.error = error
                raise NonFiniteTargetError(error)
            self._x_now = np.array(x_rec[-1], float)
            self._trace.push(self.t_s, self.physics_dt_s, rec)
            done += chunk

    def _step_physics(self, targets: np.ndarray) -> None:
        """One physics step per row of targets (k, 8): the torque PD on the driven joints
        (robots.engine.PhysicsWorld.pd_step), metrics every ``sample_period_s``."""
        if targets.shape[0] == 0:
            return
        pd_step = self.world.pd_step
        kp, kd = float(self.gains.kp_nm_per_rad), float(self.gains.kd_nm_s_per_rad)
        every = self._sample_every
        for k, row in enumerate(targets.tolist()):
            tau = pd_step(row, kp, kd)
            if self.torque_log is not None:
                self.torque_log.append(tau)
            self._step_count += 1
            if self._step_count % every == 0:
                self._targets = targets[k].copy()
                self._sample()
        self._targets = targets[-1].copy()

    def neuron_trace(self) -> NeuronTrace:
        """The last ``trace_s`` seconds of the neurons, one sample per physics step."""
        return self._trace.trace()

    def _sample(self) -> None:
        pos, quat = self.world.base_pose()
        error = self.metrics.record_base(self.t_s, pos, self.world.base_velocity(), quat, self.world.ground_height_m)
        if error is not None:
            self.error = error
            raise SimulationBlowUpError(error)

    # ------------------------------------------------------------------ state
    def fallen(self) -> bool:
        return self.metrics.fall_time_s is not None

    def state(self) -> RobotState:
        return self.world.robot_state(self.t_s, self.network.x)

    @property
    def joint_targets_rad(self) -> dict[str, float]:
        """The current targets of the eight driven joints."""
        return {name: float(v) for name, v in zip(DRIVEN_JOINTS, self._targets)}

    def snapshot(self) -> SimSnapshot:
        """Save the whole simulation now; :meth:`restore` goes back to it (as often as wanted)."""
        return snapshots.save(self.world, self.t_s, self, _SNAPSHOT_FIELDS)

    def restore(self, snap: SimSnapshot) -> None:
        """Back to a snapshot of this simulation: the run goes on bit-identically to the original."""
        snapshots.restore(self.world, snap, self)

    def drop(self, snap: SimSnapshot) -> None:
        """Free the engine's memory of a snapshot."""
        snapshots.drop(self.world, snap)

    def reset(self, gait: str | None = None) -> None:
        """Back to t = 0, standing pose, network at its initial state (optionally a new gait)."""
        if gait is not None and gait not in GAITS_AND_STAND:
            raise ValueError(f"gait {gait!r}: allowed are {', '.join(GAITS_AND_STAND)}")
        if gait is not None:
            self.standing = gait == "stand"
        self.network.reset("walk" if gait == "stand" else gait)
        if self.steering is not None:  # the same input, ramping in again from no steering
            self.steering.reset()
        self._reset_robot()

    def close(self) -> None:
        """Close the world (the engine's resources freed; idempotent)."""
        world = getattr(self, "world", None)
        if world is not None:
            world.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass
