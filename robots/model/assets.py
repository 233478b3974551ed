"""Where the Go1 model lives: found through the installed ``example-robot-data`` package.

The package is a cmeel wheel; its data sit under ``cmeel.prefix/share/example-robot-data``
inside site-packages. We locate that directory through the package's distribution
metadata, never through a path of one machine.
"""

from __future__ import annotations

import functools
import importlib.metadata
import pathlib

PACKAGE_NAME = "example-robot-data"
_SHARE_RELATIVE = "cmeel.prefix/share/example-robot-data"
GO1_URDF_RELATIVE = "robots/go1_description/urdf/go1.urdf"


@functools.lru_cache(maxsize=1)
def package_share_dir() -> pathlib.Path:
    """Absolute path of ``share/example-robot-data`` of the installed package."""
    try:
        dist = importlib.metadata.distribution(PACKAGE_NAME)
    except importlib.metadata.PackageNotFoundError as exc:
        raise FileNotFoundError(
            f"package {PACKAGE_NAME!r} is not installed (pip install {PACKAGE_NAME})"
        ) from exc
    share = pathlib.Path(str(dist.locate_file(_SHARE_RELATIVE))).resolve()
    if not share.is_dir():
        raise FileNotFoundError(f"{PACKAGE_NAME} is installed but {share} is missing")
    return share


def go1_urdf_path() -> pathlib.Path:
    """Absolute path of the Go1 URDF shipped by example-robot-data."""
    path = package_share_dir() / GO1_URDF_RELATIVE
    if not path.is_file():
        raise FileNotFoundError(f"Go1 URDF not found at {path}")
    return path


def resolve_package_uri(uri: str) -> pathlib.Path:
    """``package://example-robot-data/<rest>`` -> absolute path of <rest> in the installed package.

    The one place that turns the URDF's mesh URIs into files. Plain relative or
    absolute paths are resolved against the URDF's directory.
    """
    prefix = f"package://{PACKAGE_NAME}/"
    if uri.startswith(prefix):
        return package_share_dir() / uri[len(prefix):]
    if uri.startswith("package://"):
        raise ValueError(f"mesh URI {uri!r}: only package://{PACKAGE_NAME}/... is known")
    if uri.startswith("file://"):
        uri = uri[len("file://"):]
    path = pathlib.Path(uri)
    return path if path.is_absolute() else (go1_urdf_path().parent / path).resolve()
