"""Figure modules: each has ``*_data(runs, ...) -> DataFrame`` (what is drawn) and
``plot_*(data, ...) -> matplotlib Figure``."""

from . import common, gates, rewards, rollouts

__all__ = ["common", "gates", "rewards", "rollouts"]
