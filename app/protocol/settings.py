"""Any thread: the dashboard's settings: what ``--config`` loads and the page exports as JSON.

:class:`Settings` holds every setting the page can change, with the paper's defaults, checked
by the same validators as the commands (:mod:`app.protocol.checks`, :mod:`app.protocol.commands`).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, fields, replace
from typing import TYPE_CHECKING

from cpg.paper import GAIT_NAMES, GAITS, Couplings, LayerDrive
from cpg.paper import DEFAULT_PULSE_CURVE, PULSE_CURVES, PowerPairPulse
from robots.model import MAPPING_NAMES

from . import feature_commands as fc
from .checks import check_couplings, check_layer, check_pulse, check_window, check_choice, flag as _flag, number as _number
from .commands import EXPORT_LIMITS_S, PAPER_STRATEGY, PLOT_WINDOW_LIMITS_S, SPEED_LIMITS, STRATEGY_CHOICES

if TYPE_CHECKING:
    from cpg.transitions import LiveNetwork


@dataclass
class Settings:
    """Every setting the page can change, with the paper's defaults. The network's settings
    are the library's types (LayerDrive, Couplings, PowerPairPulse); the JSON holds their fields."""

    gait: str = "walk"
    mapping: str = "fitted"
    """The paper's physical simulation uses the mapping-function library (robots.mapping.library)."""
    speed: float = 1.0
    hip: LayerDrive = GAITS["walk"].hip
    knee: LayerDrive = GAITS["walk"].knee
    couplings: Couplings = Couplings()
    strategy: str = PAPER_STRATEGY
    pulse_curve: str = DEFAULT_PULSE_CURVE
    """Edges of every Power Pair pulse, the paper's and an edited one (cpg.paper.strategies.PULSE_CURVES)."""
    pulse: PowerPairPulse | None = None
    """An edited Power Pair pulse (None: the paper's for the pair)."""
    window: tuple[float, float] | None = None
    """An edited Wait window of F(x1) (None: the paper's for the pair)."""
    plot_window_s: float = 4.0
    export_s: float = 20.0
    follow_camera: bool = True
    auto_reset: bool = True
    shadows: bool = False
    """Shadow maps triple the cost of a frame under software WebGL (no GPU): off by default."""
    environment_light: bool = False
    """Image-based lighting from viser's environment map ("warehouse"): about halves the
    frame rate under software WebGL (docs/app-performance.md), so off by default; the
    default directional lights light the scene either way."""
    terrain: str = "flat"
    """The ground (robots.model.terrain.TERRAIN_NAMES), issue 13's Drive tab like the four below."""
    turn: float = 0.0
    """The turn input (robots.sim.steering; positive: left), in effect when nothing else steers."""
    heading_hold: bool = False
    reflex: str | None = None
    """The slope reflex's settings (robots.features.reflex.REFLEX_SETTINGS); None: off."""
    track: str | None = None
    """The track followed (robots.features.track.TRACK_NAMES); None: none."""
    follow: str = "pose"
    """What follows the track (robots.features.track.FOLLOW_MODES: the pose or the onboard camera)."""

    def validate(self) -> "Settings":
        """A checked copy; raises ValueError with one line naming the bad value."""
        return Settings(
            gait=check_choice(self.gait, GAIT_NAMES, "gait ="),
            mapping=check_choice(self.mapping, MAPPING_NAMES, "mapping ="),
            speed=_number("speed", self.speed, *SPEED_LIMITS),
            hip=check_layer("hip", self.hip),
            knee=check_layer("knee", self.knee),
            couplings=check_couplings(self.couplings),
            strategy=check_choice(self.strategy, STRATEGY_CHOICES, "strategy ="),
            pulse_curve=check_choice(self.pulse_curve, tuple(PULSE_CURVES), "pulse_curve ="),
            pulse=None if self.pulse is None else check_pulse(self.pulse),
            window=None if self.window is None else check_window(self.window),
            plot_window_s=_number("plot_window_s", self.plot_window_s, *PLOT_WINDOW_LIMITS_S),
            export_s=_number("export_s", self.export_s, *EXPORT_LIMITS_S),
            follow_camera=_flag("follow_camera", self.follow_camera),
            auto_reset=_flag("auto_reset", self.auto_reset),
            shadows=_flag("shadows", self.shadows),
            environment_light=_flag("environment_light", self.environment_light),
            terrain=fc.SetTerrain(self.terrain).terrain, turn=fc.SetTurn(self.turn).turn,
            heading_hold=fc.SetHeadingHold(self.heading_hold).enabled, reflex=fc.SetReflex(self.reflex).setting,
            track=fc.SetTrack(self.track).track, follow=fc.SetTrack(None, self.follow).follow,
        )

    def feature_commands(self, now: "Settings | None" = None) -> tuple:
        """The commands that put this Drive tab's settings in force where they differ from those
        in force ``now`` (None: a fresh run's, flat ground and everything off); the terrain first
        (a new world)."""
        now = now or Settings()
        out = []
        if self.terrain != now.terrain:
            out.append(fc.SetTerrain(self.terrain))
        if self.reflex != now.reflex:
            out.append(fc.SetReflex(self.reflex))
        if (self.track, self.follow) != (now.track, now.follow):
            out.append(fc.SetTrack(self.track, self.follow))
        if self.heading_hold != now.heading_hold:
            out.append(fc.SetHeadingHold(self.heading_hold))
        if self.turn != now.turn:
            out.append(fc.SetTurn(self.turn))
        return tuple(out)

    def to_json(self) -> str:
        return json.dumps(asdict(self.validate()), indent=2, sort_keys=True)

    @classmethod
    def from_json(cls, text: str) -> "Settings":
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ValueError(f"settings: not valid JSON ({exc.msg} at line {exc.lineno})") from None
        except RecursionError:
            raise ValueError("settings: JSON nested too deeply (an exported file is two levels deep)") from None
        if not isinstance(data, dict):
            raise ValueError("settings: expected a JSON object of settings")
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(data) - known)
        if unknown:
            raise ValueError(f"settings: unknown key {unknown[0]!r}: allowed are {', '.join(sorted(known))}")
        return cls(**data).validate()

    def apply_to_network(self, net: "LiveNetwork") -> None:
        """Set these settings on a cpg.transitions.live.LiveNetwork running their gait: the MLR parameters
        (unless they are the gait's Table 4 column), the couplings (unless the paper's), the pulse curve."""
        default = self.with_gait_defaults(self.gait)
        if (self.hip, self.knee) != (default.hip, default.knee):
            net.set_layers(hip=self.hip, knee=self.knee)
        if self.couplings != Couplings():
            net.set_couplings(self.couplings)
        net.pulse_curve = self.pulse_curve

    def with_gait_defaults(self, gait: str) -> "Settings":
        """Settings with the MLR parameters of ``gait`` from Table "gait parameter"."""
        check_choice(gait, GAIT_NAMES, "gait =")
        return replace(self, gait=gait, hip=GAITS[gait].hip, knee=GAITS[gait].knee)
