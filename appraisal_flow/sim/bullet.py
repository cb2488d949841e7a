"""PyBullet, imported without the lines its C code prints, and the collision groups every
body and ray of the backend belongs to."""

from __future__ import annotations

import ctypes
import os
import sys
from contextlib import contextmanager


@contextmanager
def quiet_c_output():
    """Silence what PyBullet's C code prints on import and connect ("pybullet build time",
    "argv[0]="), which would otherwise litter ``--json`` output, logs and test reports."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = {fd: os.dup(fd) for fd in (1, 2)}
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        for fd in saved:
            os.dup2(devnull, fd)
        yield
    finally:
        ctypes.CDLL(None).fflush(None)  # C stdio buffers a pipe: empty it while silenced
        for fd, copy in saved.items():
            os.dup2(copy, fd)
            os.close(copy)
        os.close(devnull)


with quiet_c_output():
    import pybullet as p  # noqa: E402
    from pybullet_utils.bullet_client import BulletClient  # noqa: E402


# Collision groups. Bullet's ray tests belong to group 1, so obstacles (group 1) accept
# rays and the robot (group 2) does not: the robot's rays never hit its own body.
OBSTACLE = 1
ROBOT = 2

__all__ = ["OBSTACLE", "ROBOT", "BulletClient", "p", "quiet_c_output"]
