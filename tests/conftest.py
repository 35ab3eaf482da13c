"""Test session set-up: headless OpenGL for the tests that render (MuJoCo reads MUJOCO_GL on import)."""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
