"""The physics diverged: the one error a trial's simulation raises (docs/app.md, "Errors")."""


class PhysicsDiverged(RuntimeError):
    """The physics produced NaN or a runaway velocity; names the trial step and what to change."""
