"""The one import of pybullet (quiet: Bullet writes to fd 1 and 2 directly) and :func:`quiet_fd`,
which silences a C-level file descriptor."""

from __future__ import annotations

import contextlib
import os
import sys


@contextlib.contextmanager
def quiet_fd(fd: int):
    """Point file descriptor ``fd`` (1 or 2) at /dev/null for the duration."""
    try:
        (sys.stdout if fd == 1 else sys.stderr).flush()
        saved = os.dup(fd)
    except (OSError, ValueError, AttributeError):
        yield
        return
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, fd)
        yield
    finally:
        os.dup2(saved, fd)
        os.close(saved)
        os.close(devnull)


with quiet_fd(2):  # pybullet prints its build time to the C stderr on import
    import pybullet  # noqa: E402  (the one import of pybullet: the engine's modules take it from here)
