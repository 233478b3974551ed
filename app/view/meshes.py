"""Main thread (start-up): per-user cache of the Go1 visual meshes as simplified GLB files.

The ``example-robot-data`` meshes are COLLADA files (the trunk alone 28 MB, about
2-3 s to parse). :func:`cached_urdf` converts each one once into a GLB of at most
``max_faces`` faces (``fast_simplification``), keeping the part's colour, and writes
a copy of the URDF that points at the GLB files. The cache key covers the URDF's
bytes, each mesh's size and modification time and the conversion settings, so a
changed source rebuilds the cache.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np

MAX_FACES = 6_000
"""Face budget of one converted mesh (issue 4: at most about 20k faces a mesh). 6000
keeps each part's area within 1 % and cuts the robot to about 100k triangles, which
software WebGL draws about 2.5 times faster than at 20k a mesh. The decimation stops
early where removing more would tear the surface (the trunk ends near 28k faces)."""
CACHE_FORMAT = 2
"""Bumped when the conversion changes, so old caches are not reused."""


def cache_root() -> Path:
    """The per-user cache directory: $XDG_CACHE_HOME/cpg8 or ~/.cache/cpg8."""
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "cpg8"


def _source_urdf() -> Path:
    from robots.model import go1_urdf_path

    return Path(go1_urdf_path())


def _resolve(uri: str, urdf_path: Path) -> Path:
    from robots.model import resolve_package_uri

    if uri.startswith("package://"):
        return Path(resolve_package_uri(uri))
    path = Path(uri)
    return path if path.is_absolute() else (urdf_path.parent / path).resolve()


def _mesh_uris(root: ET.Element) -> list[str]:
    uris = []
    for mesh in root.iter("mesh"):
        uri = mesh.get("filename")
        if uri and uri not in uris:
            uris.append(uri)
    return uris


def _cache_key(urdf_path: Path, sources: list[Path], max_faces: int) -> str:
    digest = hashlib.sha256()
    digest.update(f"format={CACHE_FORMAT};faces={max_faces};".encode())
    digest.update(urdf_path.read_bytes())
    for source in sources:
        stat = source.stat()
        digest.update(f"{source}:{stat.st_size}:{stat.st_mtime_ns};".encode())
    return digest.hexdigest()[:16]


def _part_colour(mesh) -> np.ndarray | None:
    """RGBA (uint8) of a loaded part, or None when the file gives it no colour."""
    import trimesh

    visual = mesh.visual
    if isinstance(visual, trimesh.visual.TextureVisuals):
        material = visual.material
        colour = getattr(material, "baseColorFactor", None)
        if colour is None:
            colour = getattr(material, "main_color", None)
        return None if colour is None else np.asarray(colour, dtype=np.uint8)
    if isinstance(visual, trimesh.visual.ColorVisuals) and visual.kind is not None:
        return np.asarray(visual.main_color, dtype=np.uint8)
    return None


def convert_mesh(source: Path, target: Path, max_faces: int = MAX_FACES) -> int:
    """Convert one mesh file into a simplified GLB at ``target``; returns its face count."""
    import fast_simplification
    import trimesh

    mesh = trimesh.load(source, force="mesh")
    colour = _part_colour(mesh)
    # COLLADA files split vertices by normal and texture coordinate; unmerged, the
    # decimation sees thousands of loose triangles and removes whole surfaces.
    mesh.merge_vertices(merge_tex=True, merge_norm=True)
    vertices = np.asarray(mesh.vertices, dtype=float)
    faces = np.asarray(mesh.faces, dtype=np.int64)
    if len(faces) > max_faces:
        vertices, faces = fast_simplification.simplify(vertices, faces, target_count=max_faces)
    out = trimesh.Trimesh(vertices=vertices, faces=faces, process=True)
    if colour is not None:
        # A PBR material (not per-vertex colours): yourdfpy then keeps it instead of the URDF's.
        material = trimesh.visual.material.PBRMaterial(
            baseColorFactor=colour, metallicFactor=0.2, roughnessFactor=0.7
        )
        out.visual = trimesh.visual.TextureVisuals(material=material)
    target.write_bytes(out.export(file_type="glb"))
    return int(len(out.faces))


def cached_urdf(
    cache_dir: Path | None = None,
    urdf_path: Path | None = None,
    max_faces: int = MAX_FACES,
    log=None,
) -> Path:
    """Path of a URDF whose meshes are cached simplified GLBs; builds the cache if needed.

    ``urdf_path`` defaults to the Go1 of ``robots.model.assets``. Safe against concurrent
    builders: each build goes to a temporary directory renamed into place.
    """
    urdf_path = Path(urdf_path) if urdf_path is not None else _source_urdf()
    if not 1_000 <= max_faces <= 1_000_000:
        raise ValueError(f"max_faces = {max_faces}: allowed range is [1000, 1000000]")
    root_dir = Path(cache_dir) if cache_dir is not None else cache_root()
    tree = ET.parse(urdf_path)
    uris = _mesh_uris(tree.getroot())
    sources = [_resolve(uri, urdf_path) for uri in uris]
    key = _cache_key(urdf_path, sources, max_faces)
    final = root_dir / f"{urdf_path.stem}-{key}"
    done = final / urdf_path.name
    if done.is_file():
        return done
    root_dir.mkdir(parents=True, exist_ok=True)
    build = Path(tempfile.mkdtemp(prefix=".build-", dir=root_dir))
    try:
        (build / "meshes").mkdir()
        names: dict[str, str] = {}
        for uri, source in zip(uris, sources):
            stem = re.sub(r"[^A-Za-z0-9_.-]", "_", source.stem)
            name = f"meshes/{stem}.glb"
            n = 1
            while name in names.values():
                n += 1
                name = f"meshes/{stem}_{n}.glb"
            faces = convert_mesh(source, build / name, max_faces)
            if log is not None:
                log(f"mesh cache: {source.name} -> {name} ({faces} faces)")
            names[uri] = name
        for mesh in tree.getroot().iter("mesh"):
            uri = mesh.get("filename")
            if uri in names:
                mesh.set("filename", names[uri])
        tree.write(build / urdf_path.name, encoding="utf-8", xml_declaration=True)
        try:
            os.rename(build, final)
        except OSError:
            if not done.is_file():  # nobody else finished it either
                raise
    finally:
        if build.exists():
            shutil.rmtree(build, ignore_errors=True)
    # Old builds of the same URDF are stale now.
    for stale in root_dir.glob(f"{urdf_path.stem}-*"):
        if stale != final and stale.is_dir():
            shutil.rmtree(stale, ignore_errors=True)
    return done


def load_urdf(path: Path):
    """Load a (cached) URDF with its visual meshes through yourdfpy."""
    from functools import partial

    import yourdfpy

    return yourdfpy.URDF.load(
        str(path),
        build_scene_graph=True,
        load_meshes=True,
        build_collision_scene_graph=False,
        load_collision_meshes=False,
        filename_handler=partial(yourdfpy.filename_handler_magic, dir=str(Path(path).parent)),
    )
