"""The eight-neuron network as a pure vector field.

State arrays have shape (n_trials, 3, 8): axis 1 is (x, y, z) of eq. (stein model),
axis 2 runs over neurons 1..8 (0-based index). Parameters are per trial and per
neuron (:class:`NetworkParams`), so one call advances many trials at once.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Sequence

import numpy as np

from ..paper.constants import (
    BOTTOM_RING,
    GAITS,
    HIP_NEURONS,
    N_NEURONS,
    TOP_RING,
    VERTICAL_PAIRS,
    Couplings,
    GaitParams,
    LayerDrive,
    SteinConstants,
    check_gait,
)
from ..paper.strategies import DEFAULT_PULSE_CURVE, PowerPairPulse
from .pulse import curve_code, pulse_drive

STEIN = SteinConstants()
N_HIP = len(HIP_NEURONS)


def ring_edges(ring: tuple[int, ...]) -> list[tuple[int, int]]:
    """Directed edges (sender, receiver), 1-based, of a ring written as a sequence."""
    return [(ring[i], ring[(i + 1) % len(ring)]) for i in range(len(ring))]


def coupling_structure() -> np.ndarray:
    """lambda of Table "coupling matrix", built from the cube of Fig. "8neuron"(b).

    Returns an (8, 8) 0/1 array, ``lam[j, i] = 1`` when neuron i+1 receives from j+1.
    """
    lam = np.zeros((N_NEURONS, N_NEURONS), dtype=int)
    for sender, receiver in ring_edges(TOP_RING) + ring_edges(BOTTOM_RING):
        lam[sender - 1, receiver - 1] = 1
    for hip, knee in VERTICAL_PAIRS:
        lam[hip - 1, knee - 1] = 1
        lam[knee - 1, hip - 1] = 1
    return lam


def coupling_weights(couplings: Couplings = Couplings()) -> np.ndarray:
    """Signed weights W[j, i] of eq. (driving signals): lambda_ji times alpha, beta, gamma or delta.

    Sender j and receiver i both in the hip layer: alpha; both knee: beta;
    hip to knee: gamma; knee to hip: delta.
    """
    lam = coupling_structure().astype(float)
    hip = np.arange(N_NEURONS) < N_HIP  # 0-based columns 0-3 are hip neurons 1-4
    strength = np.empty((N_NEURONS, N_NEURONS))
    strength[np.ix_(hip, hip)] = couplings.alpha
    strength[np.ix_(~hip, ~hip)] = couplings.beta
    strength[np.ix_(hip, ~hip)] = couplings.gamma
    strength[np.ix_(~hip, hip)] = couplings.delta
    return lam * strength


@dataclass(frozen=True)
class NetworkParams:
    """Per-trial, per-neuron parameters of eqs. (stein model) and (driving signals).

    Every array has a leading trial axis of length n_trials; neuron axes are 0-based.
    The optional Power Pair pulse (Appendix C) replaces ``drive`` of the masked
    neurons during ``[pulse_start_s, pulse_start_s + pulse_duration_s)``.
    """

    rate_per_s: np.ndarray  # (n, 8), paper: a
    drive: np.ndarray  # (n, 8), paper: f
    sine_gain: np.ndarray  # (n, 8), paper: k_1
    sine_rad_per_s: np.ndarray  # (n, 8), paper: k_2
    weights: np.ndarray  # (n, 8, 8), W[j, i] = lambda_ji * coupling
    clock_origin_s: np.ndarray  # (n,), the MLR sinusoid is sin(k_2 (t - origin))
    pulse_start_s: np.ndarray  # (n,)
    pulse_duration_s: np.ndarray  # (n,), paper: T_P; 0 means no pulse
    pulse_rise_fraction: np.ndarray  # (n,), paper: eta_R
    pulse_fall_fraction: np.ndarray  # (n,), paper: eta_F
    pulse_peak_drive: np.ndarray  # (n, 8), R_P times the source f^h
    pulse_end_drive: np.ndarray  # (n, 8), the target f^h the falling edge ends at
    pulse_mask: np.ndarray  # (n, 8), 1.0 on stimulated neurons
    pulse_curve: np.ndarray  # (n,), code of the edge shape (cpg.model.pulse.curve_code)
    stein: SteinConstants = STEIN

    @property
    def n_trials(self) -> int:
        return self.rate_per_s.shape[0]

    def take(self, index) -> "NetworkParams":
        """The parameters of a subset of trials (numpy fancy index on the trial axis)."""
        return NetworkParams(
            **{
                name: (value if name == "stein" else np.ascontiguousarray(value[index]))
                for name, value in self.__dict__.items()
            }
        )

    def with_(self, **changes) -> "NetworkParams":
        return replace(self, **changes)


def _layer_columns(hip: LayerDrive, knee: LayerDrive, attr: str) -> np.ndarray:
    """One parameter per neuron: the hip layer's for neurons 1-4, the knee layer's for 5-8."""
    return np.array([getattr(hip, attr)] * N_HIP + [getattr(knee, attr)] * (N_NEURONS - N_HIP), dtype=float)


def gait_params(
    gait: str | GaitParams,
    n_trials: int = 1,
    couplings: Couplings = Couplings(),
    clock_origin_s: float | np.ndarray = 0.0,
) -> NetworkParams:
    """Network parameters of one gait of Table "gait parameter", repeated over n_trials."""
    if isinstance(gait, str):
        gait = GAITS[check_gait(gait)]
    return layer_params(gait.hip, gait.knee, n_trials, couplings, clock_origin_s)


def layer_params(
    hip: LayerDrive,
    knee: LayerDrive,
    n_trials: int = 1,
    couplings: Couplings | np.ndarray = Couplings(),
    clock_origin_s: float | np.ndarray = 0.0,
) -> NetworkParams:
    """Network parameters from the two layers' MLR settings, repeated over n_trials."""
    if n_trials < 1:
        raise ValueError(f"n_trials = {n_trials}: must be >= 1")

    def tile(row: np.ndarray) -> np.ndarray:
        return np.tile(row, (n_trials, 1))

    if isinstance(couplings, Couplings):
        weights = np.tile(coupling_weights(couplings), (n_trials, 1, 1))
    else:
        weights = np.broadcast_to(np.asarray(couplings, float), (n_trials, N_NEURONS, N_NEURONS)).copy()
    zeros = np.zeros(n_trials)
    drive = tile(_layer_columns(hip, knee, "drive"))
    return NetworkParams(
        rate_per_s=tile(_layer_columns(hip, knee, "rate_per_s")),
        drive=drive,
        sine_gain=tile(_layer_columns(hip, knee, "sine_gain")),
        sine_rad_per_s=tile(_layer_columns(hip, knee, "sine_rad_per_s")),
        weights=weights,
        clock_origin_s=np.broadcast_to(np.asarray(clock_origin_s, float), (n_trials,)).copy(),
        pulse_start_s=zeros.copy(),
        pulse_duration_s=zeros.copy(),
        pulse_rise_fraction=zeros.copy(),
        pulse_fall_fraction=zeros.copy(),
        pulse_peak_drive=drive.copy(),
        pulse_end_drive=drive.copy(),
        pulse_mask=np.zeros((n_trials, N_NEURONS)),
        pulse_curve=np.full(n_trials, curve_code(DEFAULT_PULSE_CURVE)),
    )


def with_pulse(
    params: NetworkParams,
    pulse: PowerPairPulse,
    start_s: float | np.ndarray,
    duration_s: float,
    end_drive: np.ndarray,
) -> NetworkParams:
    """params with a Power Pair pulse (Appendix C) on ``pulse.neurons`` from start_s for duration_s.

    The stimulated neurons' f rises from ``params.drive`` to R_P times it and falls to
    ``end_drive`` (n, 8), the target gait's f; duration_s is T_P (rounded to whole steps
    by the caller).
    """
    n = params.n_trials
    mask = np.zeros((n, N_NEURONS))
    mask[:, [k - 1 for k in pulse.neurons]] = 1.0  # neurons 1-based, columns 0-based
    return params.with_(
        pulse_start_s=np.broadcast_to(np.asarray(start_s, float), (n,)).copy(),
        pulse_duration_s=np.full(n, float(duration_s)),
        pulse_rise_fraction=np.full(n, pulse.rise_fraction),
        pulse_fall_fraction=np.full(n, pulse.fall_fraction),
        pulse_peak_drive=pulse.gain_ratio * params.drive,
        pulse_end_drive=np.broadcast_to(np.asarray(end_drive, float), (n, N_NEURONS)).copy(),
        pulse_mask=mask,
        pulse_curve=np.full(n, curve_code(pulse.curve)),
    )


def logistic(u: np.ndarray) -> np.ndarray:
    """1 / (1 + exp(-u)) without overflow for any finite u (eq. (stein model))."""
    e = np.exp(-np.abs(u))
    return np.where(u >= 0, 1.0 / (1.0 + e), e / (1.0 + e))


def effective_drive(params: NetworkParams, t_s: float) -> np.ndarray:
    """The amplitude f of every neuron at time t_s, with any Power Pair pulse applied. Shape (n, 8)."""
    tau = t_s - params.pulse_start_s
    active = (tau >= 0.0) & (tau < params.pulse_duration_s)
    if not np.any(active & (params.pulse_mask.sum(axis=1) > 0)):
        return params.drive
    curve = pulse_drive(
        tau[:, None],
        params.pulse_duration_s[:, None],
        params.pulse_rise_fraction[:, None],
        params.pulse_fall_fraction[:, None],
        params.drive,
        params.pulse_peak_drive,
        params.pulse_end_drive,
        params.pulse_curve[:, None],
    )
    use = active[:, None] & (params.pulse_mask > 0)
    return np.where(use, curve, params.drive)


def driving_signal(state: np.ndarray, params: NetworkParams, t_s: float) -> np.ndarray:
    """f_ci of eq. (driving signals) for every trial and neuron. Shape (n, 8)."""
    x = state[:, 0, :]
    coupling = np.einsum("nj,nji->ni", x, params.weights)
    phase = params.sine_rad_per_s * (t_s - params.clock_origin_s)[:, None]
    return effective_drive(params, t_s) * (1.0 + params.sine_gain * np.sin(phase) + coupling)


def vector_field(state: np.ndarray, params: NetworkParams, t_s: float) -> np.ndarray:
    """d(state)/dt of eq. (stein model) for a batch of states of shape (n, 3, 8)."""
    x, y, z = state[:, 0, :], state[:, 1, :], state[:, 2, :]
    b = params.stein.adaptation
    fc = driving_signal(state, params, t_s)
    # exp(-f_ci - b y + b z) in the paper's denominator, i.e. logistic(f_ci + b y - b z).
    firing = logistic(fc + b * y - b * z)
    dx = params.rate_per_s * (firing - x)
    dy = x - params.stein.y_rate_per_s * y
    dz = x - params.stein.z_rate_per_s * z
    return np.stack([dx, dy, dz], axis=1)


def kick_hip(state: np.ndarray, dx) -> np.ndarray:
    """A copy of ``state`` (n, 3, 8) with dx added to x of the hip neurons 1-4 (dx: scalar, (4,)
    or (n, 4)): how the perturbations of Fig. "5gaits and perturbations"(f) enter (the paper
    perturbs the top layer only and does not say more; our reading, docs/reproduction.md)."""
    out = np.array(state, dtype=float)
    out[:, 0, :N_HIP] += dx
    return out


def batch_state(state: np.ndarray, n_trials: int | None = None) -> np.ndarray:
    """A state of shape (3, 8) or (n, 3, 8) as a float (n, 3, 8) array (copied)."""
    s = np.array(state, dtype=float)
    if s.shape == (3, N_NEURONS):
        s = s[None]
    if s.ndim != 3 or s.shape[1:] != (3, N_NEURONS):
        raise ValueError(f"state of shape {s.shape}: expected (3, 8) or (n_trials, 3, 8)")
    if n_trials is not None and s.shape[0] != n_trials:
        if s.shape[0] != 1:
            raise ValueError(f"state has {s.shape[0]} trials, parameters {n_trials}")
        s = np.repeat(s, n_trials, axis=0)
    return s


def stack_params(params: Sequence[NetworkParams]) -> NetworkParams:
    """Concatenate several parameter sets along the trial axis (one batched integrate call)."""
    if not params:
        raise ValueError("stack_params: need at least one parameter set")
    fields_ = {}
    for name, value in params[0].__dict__.items():
        if name == "stein":
            fields_[name] = value
        else:
            fields_[name] = np.concatenate([getattr(p, name) for p in params], axis=0)
    return NetworkParams(**fields_)
