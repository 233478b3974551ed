"""Per-user cache of the Go1 visual meshes as simplified, merged GLB files.

The ``example-robot-data`` meshes are COLLADA files (the trunk alone 28 MB, about
2-3 s to parse). :func:`cached_urdf` simplifies each one once to at most
``max_faces`` faces (``fast_simplification``), keeping the part's colour, and writes
a copy of the URDF that points at GLB files. The cache key covers the URDF's bytes,
each mesh's size and modification time and the conversion settings, so a changed
source rebuilds the cache.

Why the visuals are merged: one draw call per moving body. The Go1 has 39 visuals
(trunk, 12 leg meshes, 12 rotor cylinders, 4 foot spheres, 8 sensor meshes, 2 placeholder
boxes), but only 13 bodies move relative to each other: the root link and the 12 links
behind revolute joints; the rest hang off them through fixed joints. The cached URDF
gives each moving link exactly one visual, a GLB that merges its own visuals and those
of every link reached from it through fixed joints only, its parts coloured through a
palette texture so that they keep their colours in one mesh: the page issues 27 WebGL
draw calls a frame instead of 53 (13 for the robot instead of 39). The link and joint
tree is unchanged (fixed links stay, without visuals), so joint names and the fast joint
update of ``app.scene.RobotView`` still hold; PyBullet reads the original URDF.

Measured under software WebGL (SwiftShader, headless Chromium, this 2-core machine) the
merge does not make the page faster: ``bench/bench_app.py --seconds 20 --browser
--live-only`` reported 5.3 frames/s with 39 visuals and 4.5 merged, and side by side in
one browser (4 s each, alternating) 4.6-4.8 unmerged against 4.7-5.0 merged. There the
frame time follows the triangles, about 1.1-1.5 ms a frame per 1000 robot triangles
(the robot has about 124k): at ``max_faces=1500`` (62k) the page drew 7.2 frames/s,
without the sensors' 21k triangles 5.9 against 5.4, with each link replaced by its convex
hull 11.5, with the robot hidden about 20.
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
"""Face budget of one source mesh, applied before merging (issue 4: at most about 20k
faces a mesh). 6000 keeps each part's area within 1 % and cuts the robot to about 100k
triangles, which software WebGL draws about 2.5 times faster than at 20k a mesh. The
decimation stops early where removing more would tear the surface (the trunk ends near
28k faces)."""
CACHE_FORMAT = 3
"""Bumped when the conversion changes, so old caches are not reused (3: one merged
visual per moving link)."""
PLACEHOLDER_BOX_M = 0.001
"""A box visual no larger than this on every side is a placeholder, not a part: the
Go1's massless ``base`` link and its ``imu_link`` carry 1 mm boxes so that the links
have a visual at all. A 1 mm box is invisible at the dashboard's scale; the merge drops it."""
CYLINDER_SECTIONS = 32
"""Sides of a tessellated URDF cylinder (the rotors: 35 mm radius)."""
SPHERE_SUBDIVISIONS = 2
"""Icosphere subdivisions of a tessellated URDF sphere (320 faces; the feet: 10 mm radius)."""
DEFAULT_RGBA = (255, 255, 255, 255)
"""Colour of a part that neither its mesh nor the URDF colours (glTF's default base colour)."""
SURFACE = {"metallicFactor": 0.2, "roughnessFactor": 0.7}
"""PBR surface of every merged mesh (as the coloured parts had before merging); the colour
comes from a palette texture."""


def cache_root() -> Path:
    """The per-user cache directory: $XDG_CACHE_HOME/cpg8 or ~/.cache/cpg8."""
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "cpg8"


def _source_urdf() -> Path:
    from robots.assets import go1_urdf_path

    return Path(go1_urdf_path())


def _resolve(uri: str, urdf_path: Path) -> Path:
    from robots.assets import resolve_package_uri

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


def simplify_mesh(source: Path, max_faces: int = MAX_FACES):
    """Load one mesh file and simplify it to at most ``max_faces`` faces.

    Returns ``(vertices (n, 3), faces (m, 3), colour)`` with the part's RGBA (uint8)
    from the file, or None when the file gives it no colour.
    """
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
    return np.asarray(out.vertices, dtype=float), np.asarray(out.faces, dtype=np.int64), colour


def _primitive(geometry):
    """Vertices and faces of a URDF box, cylinder or sphere; None for a placeholder box."""
    import trimesh

    if geometry.box is not None:
        size = np.asarray(geometry.box.size, dtype=float)
        if np.all(size <= PLACEHOLDER_BOX_M):
            return None
        mesh = trimesh.creation.box(extents=size)
    elif geometry.cylinder is not None:
        mesh = trimesh.creation.cylinder(
            radius=geometry.cylinder.radius, height=geometry.cylinder.length,
            sections=CYLINDER_SECTIONS,
        )
    elif geometry.sphere is not None:
        mesh = trimesh.creation.icosphere(
            subdivisions=SPHERE_SUBDIVISIONS, radius=geometry.sphere.radius
        )
    else:
        raise ValueError("visual geometry: none of box, cylinder, sphere, mesh")
    return np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces, dtype=np.int64)


def _material_colour(visual, materials: dict) -> np.ndarray | None:
    """RGBA (uint8) of a visual's URDF <material>: its own <color> or the named one."""
    material = visual.material
    if material is None:
        return None
    colour = material.color
    if colour is None and material.name in materials:
        colour = materials[material.name].color
    if colour is None:
        return None
    # Truncated like yourdfpy's apply_visual_color, so colours match the unmerged URDF.
    return np.array([int(255 * c) for c in colour.rgba], dtype=np.uint8)


def _anchors(model) -> dict[str, tuple[str, np.ndarray]]:
    """For each link: the moving link it hangs from through fixed joints only, and the
    transform (4, 4) from that link's frame to this link's frame.

    A link moves when no joint has it as child (the root) or its parent joint is not fixed.
    """
    parent_joint = {joint.child: joint for joint in model.robot.joints}
    out: dict[str, tuple[str, np.ndarray]] = {}

    def anchor(link: str) -> tuple[str, np.ndarray]:
        if link not in out:
            joint = parent_joint.get(link)
            if joint is None or joint.type != "fixed":
                out[link] = (link, np.eye(4))
            else:
                above, transform = anchor(joint.parent)
                origin = np.eye(4) if joint.origin is None else np.asarray(joint.origin, float)
                out[link] = (above, transform @ origin)
        return out[link]

    for link in model.robot.links:
        anchor(link.name)
    return out


def _linear_to_srgb8(linear: np.ndarray) -> np.ndarray:
    """Encode linear colour values in [0, 1] as 8-bit sRGB (IEC 61966-2-1)."""
    linear = np.clip(np.asarray(linear, dtype=float), 0.0, 1.0)
    srgb = np.where(linear <= 0.0031308, 12.92 * linear, 1.055 * linear ** (1 / 2.4) - 0.055)
    return np.round(255 * srgb).astype(np.uint8)


def _merged_glb(parts: list[tuple[np.ndarray, np.ndarray, np.ndarray]]) -> tuple[bytes, int]:
    """One GLB, one mesh, one primitive from parts ``(vertices, faces, rgba)``.

    The colours go into a palette texture, one texel a colour, and each part's vertices
    point at their texel: the client draws the whole link in one call and every part
    keeps its colour. (Per-vertex colours do not reach the client: ViserUrdf copies each
    mesh, trimesh's copy keeps them only without a material, and a glTF mesh without a
    material is fully metallic in three.js.) A glTF base-colour texture is sRGB while the
    parts' colours were linear base-colour factors, so the texels are sRGB-encoded.
    """
    import trimesh
    from PIL import Image

    part_colours = np.array([c[:3] for _, _, c in parts], dtype=np.uint8)
    palette, which = np.unique(part_colours, axis=0, return_inverse=True)
    which = np.asarray(which).reshape(-1)
    texels = _linear_to_srgb8(palette / 255.0)
    image = Image.fromarray(texels.reshape(1, len(palette), 3), mode="RGB")
    offsets = np.cumsum([0] + [len(v) for v, _, _ in parts])
    vertices = np.concatenate([v for v, _, _ in parts])
    faces = np.concatenate([f + o for (_, f, _), o in zip(parts, offsets)])
    # Texel centres: with one UV per part, a triangle's UV is constant and samples its texel.
    u = (which + 0.5) / len(palette)
    uv = np.concatenate([np.tile([u_k, 0.5], (len(v), 1)) for (v, _, _), u_k in zip(parts, u)])
    # process=False: merging vertices across parts would blend their colours.
    mesh = trimesh.Trimesh(vertices=vertices, faces=faces, process=False)
    material = trimesh.visual.material.PBRMaterial(baseColorTexture=image, **SURFACE)
    mesh.visual = trimesh.visual.TextureVisuals(uv=uv, material=material)
    return mesh.export(file_type="glb"), int(len(faces))


def merge_visuals(urdf_path: Path, tree: ET.ElementTree, build: Path, max_faces: int, log=None) -> None:
    """Give each moving link of ``tree`` one visual: a GLB in ``build/meshes`` merging
    its own visuals and those of the links hanging off it through fixed joints, each
    placed by the composed joint origins times the visual origin. Rewrites ``tree``.
    """
    import yourdfpy

    model = yourdfpy.URDF.load(
        str(urdf_path), build_scene_graph=False, load_meshes=False,
        build_collision_scene_graph=False, load_collision_meshes=False,
    )
    materials = {m.name: m for m in model.robot.materials if m.name is not None}
    anchors = _anchors(model)
    loaded: dict[Path, tuple] = {}
    parts: dict[str, list] = {}
    for link in model.robot.links:
        above, link_transform = anchors[link.name]
        for visual in link.visuals:
            geometry = visual.geometry
            if geometry is None:
                continue
            if geometry.mesh is not None:
                source = _resolve(geometry.mesh.filename, urdf_path)
                if source not in loaded:
                    loaded[source] = simplify_mesh(source, max_faces)
                    if log is not None:
                        log(f"mesh cache: {source.name} ({len(loaded[source][1])} faces)")
                vertices, faces, colour = loaded[source]
                if geometry.mesh.scale is not None:
                    vertices = vertices * np.asarray(geometry.mesh.scale, dtype=float)
            else:
                primitive = _primitive(geometry)
                if primitive is None:
                    continue
                (vertices, faces), colour = primitive, None
            if colour is None:
                colour = _material_colour(visual, materials)
            if colour is None:
                colour = np.array(DEFAULT_RGBA, dtype=np.uint8)
            origin = np.eye(4) if visual.origin is None else np.asarray(visual.origin, float)
            transform = link_transform @ origin
            placed = vertices @ transform[:3, :3].T + transform[:3, 3]
            if np.linalg.det(transform[:3, :3]) < 0:  # a mirroring scale turns faces inside out
                faces = faces[:, ::-1]
            parts.setdefault(above, []).append((placed, faces, colour))

    root = tree.getroot()
    for link in root.findall("link"):
        for visual in link.findall("visual"):
            link.remove(visual)
    used: set[str] = set()
    for link in root.findall("link"):
        name = link.get("name")
        if name not in parts:
            continue
        stem = re.sub(r"[^A-Za-z0-9_.-]", "_", name)
        file_name, n = f"meshes/{stem}.glb", 1
        while file_name in used:
            n += 1
            file_name = f"meshes/{stem}_{n}.glb"
        used.add(file_name)
        data, faces = _merged_glb(parts[name])
        (build / file_name).write_bytes(data)
        if log is not None:
            log(f"mesh cache: link {name} -> {file_name} ({len(parts[name])} parts, {faces} faces)")
        # No <material>: the colours are in the GLB, one per part.
        visual = ET.SubElement(link, "visual")
        ET.SubElement(visual, "origin", xyz="0 0 0", rpy="0 0 0")
        geometry = ET.SubElement(visual, "geometry")
        ET.SubElement(geometry, "mesh", filename=file_name)


def cached_urdf(
    cache_dir: Path | None = None,
    urdf_path: Path | None = None,
    max_faces: int = MAX_FACES,
    log=None,
) -> Path:
    """Path of a URDF with one merged, simplified GLB visual per moving link; builds the
    cache if needed.

    ``urdf_path`` defaults to the Go1 of ``robots.assets``. Safe against concurrent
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
        merge_visuals(urdf_path, tree, build, max_faces, log)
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
