"""The offscreen OpenGL backend of MuJoCo's renderer, chosen before mujoco is imported: the
user's MUJOCO_GL if set, else EGL without a display (headless), else GLFW."""

from __future__ import annotations

import os

os.environ.setdefault("MUJOCO_GL", "glfw" if os.environ.get("DISPLAY") else "egl")
BACKEND = os.environ["MUJOCO_GL"]
"""The backend the renderer uses (egl, osmesa or glfw)."""
