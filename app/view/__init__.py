"""Publisher thread: what the publisher thread pushes to the pages: the scene, the plots, the lanes, the strip plot,
the reflex plot and the symmetry view."""

from __future__ import annotations

from .layout import COUPLING_COLOURS, FOOTFALL_ROWS, LEG_COLOURS, neuron_positions
from .meshes import cached_urdf, load_urdf
from .scene import RobotView, add_ground

__all__ = [
    "COUPLING_COLOURS", "FOOTFALL_ROWS", "LEG_COLOURS", "RobotView", "add_ground",
    "cached_urdf", "load_urdf", "neuron_positions",
]
