"""One object owns one PyBullet client: no global client state anywhere in the project, and no client
left connected — its owner closes it on every path, a failed build included
(cpg_lab/sim/engine.py, closed_on_failure)."""
from __future__ import annotations

import contextlib
import ctypes
import os
import sys


@contextlib.contextmanager
def c_output_silenced():
    """PyBullet prints its build time on import (to stderr) and `argv[0]=` on connect (to stdout) from C,
    straight to the file descriptors: point them at /dev/null meanwhile, so a run's first lines are its
    own. C's buffers are flushed before the descriptors come back, or the lines would only be delayed.
    Python's exceptions are raised after, so an error still shows."""
    sys.stdout.flush()
    sys.stderr.flush()
    saved = [os.dup(1), os.dup(2)]
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        yield
    finally:
        ctypes.CDLL(None).fflush(None)
        for fd, copy in zip((1, 2), saved):
            os.dup2(copy, fd)
            os.close(copy)
        os.close(devnull)


with c_output_silenced():
    import pybullet
    from pybullet_utils.bullet_client import BulletClient


def make_client(physics_dt: float, gravity, solver_iterations: int, gui: bool = False) -> BulletClient:
    """A client stepping `physics_dt` per stepSimulation, deterministic contact ordering: headless, or
    with PyBullet's window where `gui` (it needs a display)."""
    with c_output_silenced():
        client = BulletClient(connection_mode=pybullet.GUI if gui else pybullet.DIRECT)
    client.setGravity(*gravity)
    client.setPhysicsEngineParameter(fixedTimeStep=physics_dt, numSubSteps=0,
                                     numSolverIterations=solver_iterations, deterministicOverlappingPairs=1)
    return client
