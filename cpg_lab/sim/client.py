"""One object owns one PyBullet client: no global client state anywhere in the project."""
from __future__ import annotations

import pybullet
from pybullet_utils.bullet_client import BulletClient


def make_client(physics_dt: float, gravity, solver_iterations: int) -> BulletClient:
    """A headless client stepping `physics_dt` per stepSimulation, deterministic contact ordering."""
    client = BulletClient(connection_mode=pybullet.DIRECT)
    client.setGravity(*gravity)
    client.setPhysicsEngineParameter(fixedTimeStep=physics_dt, numSubSteps=0,
                                     numSolverIterations=solver_iterations, deterministicOverlappingPairs=1)
    return client
