"""Dashboard meshes: the fast joint update and the mesh cache."""

from __future__ import annotations

import os
import shutil
import time
from pathlib import Path

import numpy as np




def test_fast_joint_update_equals_update_cfg(server, urdf):
    from app.view.scene import RobotView

    view = RobotView(server, urdf, root="/fast_test")
    rng = np.random.default_rng(3)
    for _ in range(3):
        q = rng.uniform(-1.2, 1.2, len(view.joint_names))
        view.set_joints(dict(zip(view.joint_names, q)))
        fast = [(np.array(h.wxyz), np.array(h.position)) for h in view.urdf._joint_frames]
        view.urdf.update_cfg(q)
        slow = [(np.array(h.wxyz), np.array(h.position)) for h in view.urdf._joint_frames]
        for (wf, pf), (ws, ps) in zip(fast, slow):
            assert min(np.abs(wf - ws).max(), np.abs(wf + ws).max()) < 1e-6  # q and -q: one rotation
            assert np.abs(pf - ps).max() < 1e-9
    moved = [h for h in view._handles if abs(np.array(h.wxyz)[0]) < 0.9999]
    assert len(moved) == 12  # every revolute frame really turned
    view.base.remove()


def _small_urdf(tmp: Path) -> Path:
    from robots.model.assets import go1_urdf_path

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
    import trimesh

    from app.view.meshes import cached_urdf, load_urdf

    source = _small_urdf(tmp_path)
    cache = tmp_path / "cache"
    path = cached_urdf(cache, source, max_faces=5000)
    glbs = sorted(path.parent.glob("meshes/*.glb"))
    assert [g.name for g in glbs] == ["cam.glb", "hip.glb"]
    hip = trimesh.load(path.parent / "meshes" / "hip.glb", force="mesh")
    original = trimesh.load(tmp_path / "src" / "hip.dae", force="mesh")
    assert len(original.faces) > 25_000 and 1000 < len(hip.faces) <= 7500
    assert abs(hip.area - original.area) < 0.1 * original.area  # the surface survives decimation
    assert tuple(hip.visual.material.baseColorFactor[:3]) == (114, 134, 171)  # the .dae's colour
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


def test_mesh_cache_of_go1_is_small():
    from app.view.meshes import cached_urdf

    path = cached_urdf()
    sizes = [g.stat().st_size for g in path.parent.glob("meshes/*.glb")]
    assert len(sizes) == 7
    assert sum(sizes) < 5_000_000  # the .dae sources are about 38 MB
    import trimesh

    from robots.model.assets import go1_urdf_path

    trunk = trimesh.load(path.parent / "meshes" / "trunk.glb", force="mesh")
    source = trimesh.load(go1_urdf_path().parent.parent / "meshes" / "trunk.dae", force="mesh")
    assert len(trunk.faces) < 40_000 and abs(trunk.area - source.area) < 0.1 * source.area
