"""Any thread: the page's commands for issue 13's features: steering, heading hold, the terrain, the slope
reflex and the figure-eight track. Validated here like every command (app.protocol.checks); the loop's
handlers (app.simulation.handlers) apply them through :class:`app.simulation.features.Features`. Walking backward
needs no command of its own: it is the named coupling setting ``backward``
(cpg.paper.constants.NETWORK_SETTINGS), sent as the sliders' :class:`app.protocol.commands.SetCouplings`.
"""

from __future__ import annotations

from dataclasses import dataclass

from robots.features import REFLEX_SETTINGS
from robots.sim import TURN_LIMIT
from robots.model import TERRAIN_NAMES
from robots.features import FOLLOW_MODES, TRACK_NAMES

from .checks import check_choice, flag, number

TURN_RANGE = (-TURN_LIMIT, TURN_LIMIT)
"""The turn input the page accepts (robots.sim.steering: positive turns left)."""


@dataclass(frozen=True)
class SetTurn:
    """The turn input (robots.sim.steering.Steering.set_turn), in effect when neither heading hold
    nor the track follower steers."""

    turn: float

    def __post_init__(self):
        object.__setattr__(self, "turn", number("turn", self.turn, *TURN_RANGE))


@dataclass(frozen=True)
class SetHeadingHold:
    """Heading feedback on (toward the heading when it is switched on) or off."""

    enabled: bool

    def __post_init__(self):
        flag("heading hold", self.enabled)


@dataclass(frozen=True)
class SetTerrain:
    """Rebuild the world on ``terrain`` (robots.model.terrain.TERRAIN_NAMES); the run starts over."""

    terrain: str

    def __post_init__(self):
        check_choice(self.terrain, TERRAIN_NAMES, "terrain =")


@dataclass(frozen=True)
class SetReflex:
    """The slope reflex with the named settings (robots.features.reflex.REFLEX_SETTINGS), or off (None)."""

    setting: str | None

    def __post_init__(self):
        if self.setting is not None:
            check_choice(self.setting, tuple(REFLEX_SETTINGS), "reflex =")


@dataclass(frozen=True)
class SetTrack:
    """Follow the named track (robots.features.track.TRACK_NAMES) from its start, or stop (None);
    ``follow``: what steers along it (robots.features.track.FOLLOW_MODES: the pose or the onboard camera)."""

    track: str | None
    follow: str = "pose"

    def __post_init__(self):
        if self.track is not None:
            check_choice(self.track, TRACK_NAMES, "track =")
        check_choice(self.follow, FOLLOW_MODES, "follow =")


FEATURE_COMMANDS = (SetTurn, SetHeadingHold, SetTerrain, SetReflex, SetTrack)
