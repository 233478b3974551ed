"""What is simulated, apart from any engine: the Go1's constants (URDF-derived, parsed on first
use; Tables 5-6 of the paper) in :mod:`.constants`, where its URDF and meshes are (:mod:`.assets`),
the quaternion conventions (:mod:`.frames`), leg kinematics (:mod:`.kinematics`) and the terrains'
heights (:mod:`.terrain`)."""

from __future__ import annotations

from .assets import go1_urdf_path, resolve_package_uri
from .constants import MAPPING_NAMES
from .frames import roll_pitch_yaw_xyzw, xyzw_to_wxyz
from .terrain import SLOPE, TERRAIN_NAMES, height_grid, terrain_height_m

__all__ = [
    "MAPPING_NAMES", "SLOPE", "TERRAIN_NAMES", "go1_urdf_path", "height_grid",
    "resolve_package_uri", "roll_pitch_yaw_xyzw", "terrain_height_m", "xyzw_to_wxyz",
]
