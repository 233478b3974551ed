"""The mesh cache (app/meshes.py): simplified parts merged into one visual per moving link,
placed as the original URDF places them, with their colours; warm and stale caches."""

from __future__ import annotations

import json
import os
import shutil
import struct
import time
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pytest
import trimesh
import yourdfpy
from scipy.spatial import cKDTree

from robots.assets import go1_urdf_path, resolve_package_uri

PLACEHOLDER_M = 0.0011
"""Boxes no larger than this (the Go1's 1 mm base and IMU boxes) are not parts."""


# ---------------------------------------------------------------- helpers

def _load_original(path: Path):
    """The source URDF as yourdfpy shows it, meshes and all (no cache involved)."""
    path = Path(path)

    def handler(fname: str) -> str:
        if fname.startswith("package://"):
            return str(resolve_package_uri(fname))
        return str(fname if os.path.isabs(fname) else path.parent / fname)

    return yourdfpy.URDF.load(
        str(path), build_scene_graph=True, load_meshes=True, build_collision_scene_graph=False,
        load_collision_meshes=False, filename_handler=handler,
    )


def _parts(model, cfg=None):
    """(geometry, vertices in the root link's frame) of every visual of a yourdfpy model."""
    if cfg is not None:
        model.update_cfg(cfg)
    scene = model.scene
    out = []
    for node in scene.graph.nodes_geometry:
        transform, name = scene.graph.get(node)
        geom = scene.geometry[name]
        out.append((geom, trimesh.transform_points(geom.vertices, transform)))
    return out


def _is_placeholder(geom) -> bool:
    return bool(np.all(geom.extents <= PLACEHOLDER_M))


def _srgb8_to_linear8(srgb: np.ndarray) -> np.ndarray:
    """glTF base-colour textures are sRGB (IEC 61966-2-1): decode to linear, scaled to 0-255."""
    c = np.asarray(srgb, dtype=float) / 255.0
    return 255.0 * np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def _shown_colour(geom) -> np.ndarray:
    """RGB (0-255) an unmerged part shows: its material's base colour or its face colour."""
    visual = geom.visual
    if isinstance(visual, trimesh.visual.TextureVisuals):
        return np.asarray(visual.material.baseColorFactor[:3], dtype=float)
    return np.asarray(visual.main_color[:3], dtype=float)


def _face_colours(geom) -> np.ndarray:
    """RGB (0-255, linear) of each face of a merged mesh, read through its texture."""
    vertex_srgb = geom.visual.to_color().vertex_colors[:, :3]
    return np.round(_srgb8_to_linear8(vertex_srgb[geom.faces[:, 0]]))


def _glb_json(path: Path) -> dict:
    data = path.read_bytes()
    length = struct.unpack("<I", data[12:16])[0]
    return json.loads(data[20:20 + length])


def _moving_links(path: Path) -> set[str]:
    """Root link and every child of a non-fixed joint, read from the URDF's XML."""
    root = ET.parse(path).getroot()
    children = {j.find("child").get("link") for j in root.findall("joint")}
    moving = {j.find("child").get("link") for j in root.findall("joint") if j.get("type") != "fixed"}
    return moving | {link.get("name") for link in root.findall("link") if link.get("name") not in children}


def _visual_links(path: Path) -> dict[str, list[ET.Element]]:
    root = ET.parse(path).getroot()
    return {link.get("name"): link.findall("visual") for link in root.findall("link") if link.findall("visual")}


def _compare_with_original(original, merged, cfg, d95_m: float, max_m: float):
    """Each original part lies on the merged surface and shows its colour there."""
    original_parts = [(g, v) for g, v in _parts(original, cfg) if not _is_placeholder(g)]
    merged_parts = _parts(merged, cfg)
    points, colours = [], []
    for geom, vertices in merged_parts:
        samples, faces = trimesh.sample.sample_surface(
            trimesh.Trimesh(vertices, geom.faces, process=False), 60_000, seed=0
        )
        points.append(samples)
        colours.append(_face_colours(geom)[faces])
    tree, colours = cKDTree(np.concatenate(points)), np.concatenate(colours)
    rng = np.random.default_rng(0)
    for geom, vertices in original_parts:
        if len(vertices) > 20_000:
            vertices = vertices[rng.choice(len(vertices), 20_000, replace=False)]
        distance, nearest = tree.query(vertices)
        where = f"part of {len(geom.faces)} faces coloured {_shown_colour(geom)}"
        assert np.percentile(distance, 95) < d95_m and distance.max() < max_m, where
        found, counts = np.unique(colours[nearest], axis=0, return_counts=True)
        assert np.abs(found[counts.argmax()] - _shown_colour(geom)).max() <= 1, where
    union_original = np.concatenate([v for _, v in original_parts])
    union_merged = np.concatenate([v for _, v in merged_parts])
    assert np.abs(union_original.min(0) - union_merged.min(0)).max() < 0.003
    assert np.abs(union_original.max(0) - union_merged.max(0)).max() < 0.003


# ------------------------------------------------------- small URDFs

def _two_link_urdf(tmp: Path) -> Path:
    meshes = go1_urdf_path().parent.parent / "meshes"
    (tmp / "src").mkdir()
    shutil.copy(meshes / "hip.dae", tmp / "src" / "hip.dae")
    shutil.copy(meshes / "depthCamera.dae", tmp / "src" / "cam.dae")
    urdf = tmp / "src" / "two.urdf"
    urdf.write_text(
        """<?xml version="1.0"?>
<robot name="two">
  <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
  <link name="base"><visual><geometry><mesh filename="hip.dae"/></geometry></visual></link>
  <link name="cam"><visual><geometry><mesh filename="cam.dae"/></geometry></visual></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="cam"/><axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
"""
    )
    return urdf


def test_mesh_cache_simplifies_keeps_colour_and_rebuilds_on_change(tmp_path):
    from app.meshes import cached_urdf, load_urdf

    source = _two_link_urdf(tmp_path)
    cache = tmp_path / "cache"
    path = cached_urdf(cache, source, max_faces=5000)
    glbs = sorted(path.parent.glob("meshes/*.glb"))
    assert [g.name for g in glbs] == ["base.glb", "cam.glb"]  # one per moving link
    hip = trimesh.load(path.parent / "meshes" / "base.glb", force="mesh")
    original = trimesh.load(tmp_path / "src" / "hip.dae", force="mesh")
    assert len(original.faces) > 25_000 and 1000 < len(hip.faces) <= 7500
    assert abs(hip.area - original.area) < 0.1 * original.area  # the surface survives decimation
    assert np.all(_face_colours(hip) == (114, 134, 171))  # the .dae's colour
    model = load_urdf(path)
    assert len(model.scene.geometry) == 2

    # Warm: same directory, nothing rewritten.
    stamp = glbs[1].stat().st_mtime_ns
    assert cached_urdf(cache, source, max_faces=5000) == path
    assert glbs[1].stat().st_mtime_ns == stamp

    # A changed source gives a new cache entry and the stale one goes.
    os.utime(tmp_path / "src" / "hip.dae", ns=(time.time_ns(), time.time_ns() + 10**9))
    new = cached_urdf(cache, source, max_faces=5000)
    assert new != path and new.is_file() and not path.exists()


def test_fixed_chains_merge_into_their_moving_link(tmp_path):
    """Two fixed joints in a row with turned origins, primitives with inline and named
    colours, a placeholder box: all land on the moving link, placed and coloured as before."""
    from app.meshes import cached_urdf, load_urdf

    src = tmp_path / "src"
    src.mkdir()
    shutil.copy(go1_urdf_path().parent.parent / "meshes" / "depthCamera.dae", src / "cam.dae")
    source = src / "chain.urdf"
    source.write_text(
        """<?xml version="1.0"?>
<robot name="chain">
  <material name="red"><color rgba="0.8 0.1 0.1 1"/></material>
  <link name="base">
    <visual><geometry><box size="0.001 0.001 0.001"/></geometry></visual>
    <visual><origin xyz="0 0 0.05" rpy="0 0 0"/><geometry><box size="0.2 0.1 0.05"/></geometry>
      <material name="blue"><color rgba="0.1 0.2 0.9 1"/></material></visual>
  </link>
  <link name="mount"><visual><origin xyz="0.02 0 0" rpy="0 1.5707963 0"/>
    <geometry><cylinder radius="0.03" length="0.04"/></geometry><material name="red"/></visual></link>
  <link name="tip"><visual><origin xyz="0 0.01 0" rpy="0.3 0 0"/>
    <geometry><mesh filename="cam.dae" scale="2 2 2"/></geometry></visual></link>
  <link name="ball"><visual><geometry><sphere radius="0.02"/></geometry><material name="red"/></visual></link>
  <link name="arm"><visual><geometry><box size="0.1 0.02 0.02"/></geometry>
    <material name="green"><color rgba="0.1 0.7 0.2 1"/></material></visual></link>
  <joint name="f1" type="fixed"><parent link="base"/><child link="mount"/>
    <origin xyz="0.1 0.05 0.02" rpy="0 0 0.7"/></joint>
  <joint name="f2" type="fixed"><parent link="mount"/><child link="tip"/>
    <origin xyz="0.03 -0.02 0.01" rpy="0.4 -0.2 1.1"/></joint>
  <joint name="r" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/>
    <origin xyz="-0.1 0 0.1" rpy="0 0 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <joint name="f3" type="fixed"><parent link="arm"/><child link="ball"/>
    <origin xyz="0.05 0 0" rpy="0 0.5 0"/></joint>
</robot>
"""
    )
    path = cached_urdf(tmp_path / "cache", source, max_faces=5000)
    visuals = _visual_links(path)
    assert set(visuals) == {"base", "arm"} == _moving_links(path)
    assert all(len(v) == 1 and v[0].find("material") is None for v in visuals.values())
    merged, original = load_urdf(path), _load_original(source)
    base = merged.scene.geometry["base.glb"]
    # blue box, red cylinder, the camera's own near-black: the placeholder box is gone.
    assert len(np.unique(_face_colours(base), axis=0)) == 3
    assert len(base.faces) == 12 + len(trimesh.creation.cylinder(0.03, 0.04, sections=32).faces) + 1232
    for q in (-1.3, 0.0, 0.9):
        cfg = np.array([q])
        # Nothing here is decimated and the tessellations are yourdfpy's (its sphere is one
        # subdivision finer, a superset of ours): every merged vertex sits on an original
        # vertex of the same colour.
        parts = [(g, v) for g, v in _parts(original, cfg) if not _is_placeholder(g)]
        tree = cKDTree(np.concatenate([v for _, v in parts]))
        colour_of = np.concatenate([np.tile(_shown_colour(g), (len(v), 1)) for g, v in parts])
        for geom, vertices in _parts(merged, cfg):
            distance, nearest = tree.query(vertices)
            assert distance.max() < 1e-6
            vertex_colour = np.round(_srgb8_to_linear8(geom.visual.to_color().vertex_colors[:, :3]))
            assert np.abs(vertex_colour - colour_of[nearest]).max() <= 1
        _compare_with_original(original, merged, cfg, d95_m=0.002, max_m=0.004)


# --------------------------------------------------------------- the Go1

@pytest.fixture(scope="module")
def go1_cache() -> Path:
    from app.meshes import cached_urdf

    return cached_urdf()


def test_mesh_cache_of_go1_is_small_and_one_draw_call_a_link(go1_cache):
    glbs = sorted(go1_cache.parent.glob("meshes/*.glb"))
    assert len(glbs) == 13
    assert sum(g.stat().st_size for g in glbs) < 5_000_000  # the .dae sources are about 38 MB
    for glb in glbs:
        tree = _glb_json(glb)
        assert len(tree["meshes"]) == 1 and len(tree["meshes"][0]["primitives"]) == 1, glb.name
        assert len(tree["materials"]) == 1, glb.name
    base = trimesh.load(go1_cache.parent / "meshes" / "base.glb", force="mesh")
    trunk = trimesh.load(go1_urdf_path().parent.parent / "meshes" / "trunk.dae", force="mesh")
    assert len(base.faces) < 60_000 and base.area > 0.9 * trunk.area


def test_cached_go1_has_one_visual_per_moving_link_and_the_same_tree(go1_cache):
    source = go1_urdf_path()
    moving = _moving_links(source)
    assert len(moving) == 13
    visuals = _visual_links(go1_cache)
    assert set(visuals) == moving
    for link, elements in visuals.items():
        assert len(elements) == 1 and elements[0].find("material") is None, link
        assert elements[0].find("geometry/mesh").get("filename") == f"meshes/{link}.glb"

    def tree(path):
        root = ET.parse(path).getroot()
        joints = sorted(
            (j.get("name"), j.get("type"), j.find("parent").get("link"), j.find("child").get("link"),
             ET.tostring(j.find("origin")) if j.find("origin") is not None else b"")
            for j in root.findall("joint")
        )
        return joints, sorted(link.get("name") for link in root.findall("link"))

    assert tree(go1_cache) == tree(source)


@pytest.fixture(scope="module")
def go1_models(go1_cache):
    from app.meshes import load_urdf

    return _load_original(go1_urdf_path()), load_urdf(go1_cache)


def test_merged_go1_matches_the_original_pose_by_pose(go1_models):
    """At random joint angles every original part (sensors, rotors, feet included) lies
    within a few mm of the merged surface, which shows the part's colour there."""
    original, merged = go1_models
    names = merged.actuated_joint_names
    assert list(names) == list(original.actuated_joint_names)
    low = np.array([merged.joint_map[n].limit.lower for n in names])
    high = np.array([merged.joint_map[n].limit.upper for n in names])
    rng = np.random.default_rng(7)
    for _ in range(3):
        # Decimation moves the trunk's surface by up to about 12 mm in places.
        _compare_with_original(original, merged, rng.uniform(low, high), d95_m=0.005, max_m=0.02)


def test_merged_go1_keeps_its_colours(go1_models):
    original, merged = go1_models
    for name, geom in merged.scene.geometry.items():
        assert len(np.unique(_face_colours(geom), axis=0)) > 1, name  # rotor, foot or sensor beside the link
    base = merged.scene.geometry["base.glb"]
    colours, area = _face_colours(base), base.area_faces
    found, which = np.unique(colours, axis=0, return_inverse=True)
    dominant = found[np.bincount(np.asarray(which).reshape(-1), weights=area).argmax()]
    trunk = max((g for g, _ in _parts(original)), key=lambda g: len(g.faces))  # the 28 MB trunk
    assert np.abs(dominant - _shown_colour(trunk)).max() <= 1  # an 8-bit sRGB texel: within 1
    # The sensors hang off the trunk through fixed joints: inside the merged trunk's box.
    original.update_cfg(np.zeros(len(original.actuated_joint_names)))
    low, high = base.bounds
    for link in original.link_map:
        if link.startswith(("camera_", "ultraSound_")) and original.link_map[link].visuals:
            position = original.get_transform(link, original.base_link)[:3, 3]
            assert np.all(position > low - 1e-3) and np.all(position < high + 1e-3), link
