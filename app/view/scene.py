"""Publisher thread (pose pushes) and viser's threads (lighting, follow camera): the 3D scene: the Go1 from its cached URDF, the network cube, foot trails, the ground.

Only wiring of viser objects; poses come from :class:`robots.sim.snapshots.RobotState`.
"""

from __future__ import annotations

import time

import numpy as np
import trimesh
import viser
from viser.extras import ViserUrdf

from robots.model import xyzw_to_wxyz

from .camera import FollowCamera
from .layout import (
    COUPLING_COLOURS,
    MAPPING_COLOUR,
    coupling_arrows,
    mapping_arrows,
    neuron_label,
    neuron_positions,
    potential_colour,
)
from .viser_adapter import joint_frames

ROBOT_ROOT = "/go1"
COUPLING_SYMBOLS = {"alpha": "α", "beta": "β", "gamma": "γ", "delta": "δ"}
NETWORK_OFFSET_M = np.array([0.0, 0.0, 0.5])
"""Where the network cube floats relative to the robot's base (x, y) and the ground (z):
above the robot, so any camera orbit and any heading of the robot show both."""
LABELS_ROOT = "/network_labels"
"""The cube's labels sit in this frame, fixed at the origin, at world positions sent with each
move of the cube: viser's label renderer places a label by its parent's world matrix before the
frame updates it, so labels in the cube's moving frame were drawn one frame behind the spheres
(measured: 22-439 px at one software-rendered frame a second)."""


def _quat_mul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of wxyz quaternions, batched over the leading axis."""
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )


def _matrix_to_wxyz(matrix: np.ndarray) -> np.ndarray:
    return np.asarray(viser.transforms.SO3.from_matrix(matrix).wxyz, dtype=float)


class RobotView:
    """The Go1 in viser with a fast joint update.

    ``ViserUrdf.update_cfg`` recomputes and resends all 45 joint frames. For a
    revolute joint the child frame is ``origin * Rot(axis, q)`` with a constant
    origin, so :meth:`set_joints` only recomputes and sends the rotations of the 12
    revolute joints' frames; fixed joints never move (tested equal to update_cfg).
    """

    def __init__(self, server: viser.ViserServer, urdf, root: str = ROBOT_ROOT):
        self.base = server.scene.add_frame(root, show_axes=False)
        self.urdf = ViserUrdf(server, urdf, root_node_name=root)
        self.joint_names = tuple(self.urdf.get_actuated_joint_names())
        joints = list(urdf.joint_map.values())
        frames = joint_frames(self.urdf)  # one per joint, in joint_map order (visual scene)
        self._handles = []
        origins, axes = [], []
        for name in self.joint_names:
            index = next(i for i, j in enumerate(joints) if j.name == name)
            joint = joints[index]
            if joint.type not in ("revolute", "continuous"):
                raise ValueError(f"joint {name}: type {joint.type}, the fast path needs revolute")
            self._handles.append(frames[index])
            origin = np.eye(4) if joint.origin is None else np.asarray(joint.origin, dtype=float)
            origins.append(_matrix_to_wxyz(origin[:3, :3]))
            axis = np.asarray(joint.axis, dtype=float)
            axes.append(axis / np.linalg.norm(axis))
        self._origin_wxyz = np.array(origins)
        self._axes = np.array(axes)
        self.set_joints(dict.fromkeys(self.joint_names, 0.0))
        self.urdf.update_cfg(np.zeros(len(self.joint_names)))

    def joint_wxyz(self, angles_rad: np.ndarray) -> np.ndarray:
        """Rotation (wxyz) of each revolute joint's child frame for angles in joint_names order."""
        half = 0.5 * np.asarray(angles_rad, dtype=float)[:, None]
        rot = np.concatenate([np.cos(half), np.sin(half) * self._axes], axis=1)
        return _quat_mul(self._origin_wxyz, rot)

    def set_joints(self, angles: dict[str, float]) -> None:
        """Fast path: send only the 12 revolute frames' rotations."""
        values = np.array([angles[name] for name in self.joint_names], dtype=float)
        for handle, wxyz in zip(self._handles, self.joint_wxyz(values)):
            handle.wxyz = wxyz

    def set_joints_subset(self, angles_rad: np.ndarray, which: np.ndarray) -> None:
        """Send the rotations of the joints where ``which`` is True (angles in joint_names order)."""
        wxyz = self.joint_wxyz(angles_rad)
        for k in np.flatnonzero(which):
            self._handles[k].wxyz = wxyz[k]

    def set_base(self, position_m, quat_xyzw) -> None:
        self.base.position = np.asarray(position_m, dtype=float)
        self.base.wxyz = xyzw_to_wxyz(quat_xyzw)


class NetworkView:
    """The eight neurons as spheres on the cube, the couplings as labelled arrows."""

    def __init__(self, server: viser.ViserServer, root: str = "/network", size_m: float = 0.25):
        self.server, self.root, self.size_m = server, root, size_m
        self.frame = server.scene.add_frame(root, show_axes=False, position=tuple(NETWORK_OFFSET_M))
        self.positions = neuron_positions(size_m)
        # One batched mesh for the eight spheres: a push is two messages (colours, scales),
        # not sixteen.
        ball = trimesh.creation.icosphere(subdivisions=2, radius=0.03)
        self.spheres = server.scene.add_batched_meshes_simple(
            f"{root}/neurons", np.asarray(ball.vertices, np.float32), np.asarray(ball.faces, np.uint32),
            batched_wxyzs=np.tile([1.0, 0.0, 0.0, 0.0], (8, 1)), batched_positions=self.positions,
            batched_scales=np.full(8, 0.7), batched_colors=np.array([potential_colour(0.0)] * 8, np.uint8),
            cast_shadow=False, receive_shadow=False,
        )
        server.scene.add_frame(LABELS_ROOT, show_axes=False)
        self._labels: list[tuple[viser.LabelHandle, np.ndarray]] = []
        """Each label of the cube and its place in the cube's frame (m)."""
        self.neuron_label_positions_m = []
        """Where each neuron's label sits in the cube's frame (m), neurons 1-8."""
        for i, p in enumerate(self.positions):
            # Outward from the cube's vertical axis, above a hip sphere and below a knee
            # sphere, so labels clear the rings' arrows and each other.
            outward = np.array([p[0], p[1], 0.0]) / max(np.linalg.norm(p[:2]), 1e-9)
            top = i < 4
            self.neuron_label_positions_m.append(p + 0.04 * outward + np.array([0.0, 0.0, 0.045 if top else -0.045]))
            self._add_label(f"x{i + 1}_label", neuron_label(i + 1), self.neuron_label_positions_m[-1],
                            font_screen_scale=0.7, anchor="bottom-center" if top else "top-center")
        self.coupling_labels: dict[str, viser.LabelHandle] = {}
        self._shown_couplings = None
        for name, segs in coupling_arrows(size_m).items():
            server.scene.add_arrows(
                f"{root}/{name}", segs, COUPLING_COLOURS[name],
                shaft_radius=0.004, head_radius=0.011, head_length=0.025,
            )
            mid = segs[0].mean(axis=0)
            self.coupling_labels[name] = self._add_label(
                f"{name}_label", COUPLING_SYMBOLS[name], mid + np.array([0.0, 0.0, 0.02]), font_screen_scale=0.8,
                # gamma and delta run side by side: their labels face away from each other
                anchor={"gamma": "center-left", "delta": "center-right"}.get(name, "center-center"),
            )
        self._add_label("title", "hip (top) / knee (bottom)", np.array([0.0, 0.0, size_m + 0.09]),
                        font_screen_scale=0.7, anchor="bottom-center")
        self._last = np.full(8, np.nan)
        self.mapping = None
        """The arrows i -> sigma(i) of the symmetry element chosen on the page (None: none)."""

    def _add_label(self, name: str, text: str, local_m: np.ndarray, **style) -> viser.LabelHandle:
        """A label of the cube at ``local_m`` in the cube's frame (sent as a world position)."""
        handle = self.server.scene.add_label(f"{LABELS_ROOT}/{name}", text, position=NETWORK_OFFSET_M + local_m,
                                             **style)
        self._labels.append((handle, np.asarray(local_m, float)))
        return handle

    def show_mapping(self, images) -> None:
        """Arrows from each neuron to its image (``images[i - 1]`` = sigma(i)); None removes them."""
        if self.mapping is not None:
            self.mapping.remove()
            self.mapping = None
        segs = mapping_arrows(images, self.size_m) if images is not None else np.zeros((0, 2, 3))
        if len(segs):
            self.mapping = self.server.scene.add_arrows(f"{self.root}/sigma", segs, MAPPING_COLOUR, shaft_radius=0.003,
                                                        head_radius=0.012, head_length=0.03)

    def show_couplings(self, couplings) -> None:
        """Each coupling's label with its value (cpg.paper.constants.Couplings): walking backward shows
        gamma and delta exchanged (issue 13)."""
        if couplings is None or couplings == self._shown_couplings:
            return
        self._shown_couplings = couplings
        for name, label in self.coupling_labels.items():
            label.text = f"{COUPLING_SYMBOLS[name]} {getattr(couplings, name):+.2f}".replace("-", "−")

    def colours_and_scales(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Colour (8, 3) uint8 and scale (8,) of the spheres for potentials x (8,)."""
        x = np.asarray(x, dtype=float)
        colours = np.array([potential_colour(v) for v in x], np.uint8)
        scales = np.where(np.isfinite(x), 0.7 + 0.5 * np.clip(np.nan_to_num(x) / 1.6, 0.0, 1.0), 0.7)
        return colours, scales.astype(np.float32)

    def set_potentials(self, x: np.ndarray) -> None:
        """Update the spheres when some x_i moved by 0.01 or more (only what changed is sent)."""
        x = np.asarray(x, dtype=float)
        if np.all(np.abs(x - self._last) < 0.01):
            return
        self._last = x.copy()
        colours, scales = self.colours_and_scales(x)
        self.spheres.batched_colors = colours
        self.spheres.batched_scales = scales

    def follow(self, base_position_m) -> None:
        """The cube over the robot's base; its labels with it (world positions, LABELS_ROOT)."""
        origin = np.array([float(base_position_m[0]) + NETWORK_OFFSET_M[0],
                           float(base_position_m[1]) + NETWORK_OFFSET_M[1], NETWORK_OFFSET_M[2]])
        self.frame.position = tuple(origin)
        for handle, local_m in self._labels:
            handle.position = origin + local_m


class FootTrails:
    """Foot paths of the last few cycles as line segments, one colour per foot."""

    COLOURS = np.array([(230, 80, 80), (80, 160, 230), (90, 200, 90), (230, 190, 60)], dtype=np.uint8)

    def __init__(self, server: viser.ViserServer, root: str = "/trails"):
        self.server = server
        self.root = root
        self.handle = None

    def set_paths(self, feet_m: np.ndarray) -> None:
        """feet_m: (m, 4, 3) foot positions oldest first."""
        feet_m = np.asarray(feet_m, dtype=np.float32)
        if feet_m.shape[0] < 2:
            return
        segs = np.stack([feet_m[:-1], feet_m[1:]], axis=2)  # (m-1, 4, 2, 3)
        segs = segs.transpose(1, 0, 2, 3).reshape(-1, 2, 3)
        colours = np.repeat(self.COLOURS, feet_m.shape[0] - 1, axis=0)
        colours = np.stack([colours, colours], axis=1)
        if self.handle is None or self.handle.points.shape != segs.shape:
            if self.handle is not None:
                self.handle.remove()
            self.handle = self.server.scene.add_line_segments(
                self.root, segs, colours, thickness=2.0, thickness_units="screen"
            )
        else:
            self.handle.points = segs


ENVIRONMENT_HDRI = "warehouse"
"""viser's preset for the optional image-based lighting (its default)."""


FILL_LIGHT_INTENSITY = 2.5
"""Hemisphere light (sky above, ground below) standing in for the environment map's
ambient part when the map is off; without it the Go1's dark parts render black."""


def configure_lighting(server: viser.ViserServer, shadows: bool, environment_light: bool) -> None:
    """Default directional lights (with or without shadow maps) and either the
    environment map or a cheap hemisphere fill light: the one place the scene's
    lighting is set."""
    server.scene.configure_default_lights(enabled=True, cast_shadow=bool(shadows))
    server.scene.configure_environment_map(ENVIRONMENT_HDRI if environment_light else None)
    server.scene.add_light_hemisphere(
        "/lights/fill", sky_color=(255, 255, 255), ground_color=(120, 110, 100),
        intensity=FILL_LIGHT_INTENSITY, position=(0.0, 0.0, 1.0), visible=not environment_light,
    )


def add_ground(server: viser.ViserServer) -> None:
    server.scene.add_grid(
        "/ground", width=40.0, height=40.0, cell_size=0.25, section_size=1.0,
        plane="xy", position=(0.0, 0.0, 0.0), infinite_grid=True, fade_distance=12.0,
    )


JOINT_EPS_RAD = 2e-4
"""A joint rotation is resent only when its angle moved by more than this."""
BASE_EPS_M = 2e-4
TRAIL_S = 1.0
TRAIL_EVERY_S = 0.2
"""Foot trails (the last TRAIL_S of the feet) are redrawn at most this often (wall time)."""


class SceneView:
    """The 3D scene of the page: robot, network cube, foot trails and the camera that follows."""

    def __init__(self, server: viser.ViserServer, urdf, shadows: bool, environment_light: bool):
        self.server = server
        server.scene.set_up_direction("+z")
        self.lighting = (bool(shadows), bool(environment_light))
        configure_lighting(server, *self.lighting)
        add_ground(server)
        self.robot = RobotView(server, urdf)
        self.network = NetworkView(server)
        self.trails = FootTrails(server)
        self.camera = FollowCamera(server)
        self.follow_camera = True
        self._last_base = None
        self._last_joints = None
        self._last_trail = 0.0

    def set_lighting(self, shadows: bool, environment_light: bool) -> None:
        if (bool(shadows), bool(environment_light)) != self.lighting:
            self.lighting = (bool(shadows), bool(environment_light))
            configure_lighting(self.server, *self.lighting)

    def show_pose(self, state, robot_rows) -> None:
        """Push what changed since the last push: base, moved joints, neuron spheres, trails."""
        base = np.concatenate([np.asarray(state.base_position_m, float), np.asarray(state.base_quat_xyzw, float)])
        joints = np.array([state.joint_angles_rad[n] for n in self.robot.joint_names], float)
        self.camera.note_time(state.t_s)
        with self.server.atomic():
            if self._last_base is None or np.abs(base - self._last_base).max() > BASE_EPS_M:
                self.robot.set_base(state.base_position_m, state.base_quat_xyzw)
                self.network.follow(state.base_position_m)
                self._last_base = base
            if self._last_joints is None:
                self.robot.set_joints(state.joint_angles_rad)
                self._last_joints = joints
            else:
                moved = np.abs(joints - self._last_joints) > JOINT_EPS_RAD
                if np.any(moved):
                    self.robot.set_joints_subset(joints, moved)
                    self._last_joints = np.where(moved, joints, self._last_joints)
            self.network.set_potentials(state.neuron_x)
        now = time.perf_counter()
        if now - self._last_trail > TRAIL_EVERY_S:
            self._last_trail = now
            rows = robot_rows.last(TRAIL_S)
            if len(rows) > 2:
                feet = rows[::2, 8:20].reshape(-1, 4, 3)  # app.simulation.record.ROBOT_COLUMNS foot1_x_m..foot4_z_m
                self.trails.set_paths(feet)
        if self.follow_camera:
            self.camera.follow(state.base_position_m)
