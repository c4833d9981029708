"""Watching runs as they learn (docs/app.md): the `logger` config group (conf/logger/) streams each
trial's row of trials.parquet to TensorBoard, MLflow, or both. Loggers are presentation: they name no
run folder and decide no number, and with none chosen the run is the run it always was."""
from __future__ import annotations

from pathlib import Path
from typing import Sequence

import pandas as pd
from omegaconf import DictConfig, OmegaConf

from cpg_lab.app.loggers import mlflow as mlflow_logger
from cpg_lab.app.loggers.base import require, rows_of
from cpg_lab.app.loggers.composite import Loggers
from cpg_lab.app.loggers.tensorboard import TensorBoardLogger
from cpg_lab.config.compose import CONF
from cpg_lab.config.errors import ConfigError

NONE = "none"


def options(conf_dir: Path = CONF) -> list[str]:
    """The logger group's options, as its folder has them: none first."""
    found = sorted(p.stem for p in (conf_dir / "logger").glob("*.yaml"))
    return sorted(found, key=lambda name: name != NONE)


def chosen(cfg: DictConfig) -> list[str]:
    """The loggers a composed config turns on (its logger node's non-null entries)."""
    node = OmegaConf.select(cfg, "logger", default=None)
    return [] if node is None else [name for name, value in node.items() if value is not None]


def check_logger_choice(argv: Sequence[str]) -> None:
    """A logger the group has not (`logger=wandb`): one line naming those it has, before Hydra starts
    (whose own message would take five lines and exit 1)."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    lines = [a for a in argv if "=" in a and not a.startswith("-")]
    try:
        parsed = OverridesParser.create().parse_overrides(lines)
    except Exception:  # noqa: BLE001 - Hydra reports it
        return
    known = options()
    for o in parsed:
        if o.key_or_group != "logger" or o.is_delete():
            continue
        values = list(o.sweep_string_iterator()) if o.is_sweep_override() else [o.get_value_element_as_str()]
        names = [n.strip() for v in values for n in v.strip("[]").split(",") if n.strip()]
        unknown = [n for n in names if n not in known]
        if unknown:
            raise ConfigError(f"logger={unknown[0]}: no such logger; the loggers are {', '.join(known)} "
                              "(several at once: logger=[tensorboard,mlflow])")


def check_loggers(cfg: DictConfig) -> None:
    """Everything a chosen logger needs, before the run touches its folder: its library, sane
    settings, a tracking store that can be written or answers. Each failure is one line."""
    for name in chosen(cfg):
        node = cfg.logger[name]
        if int(node.every) < 1:
            raise ConfigError(f"logger.{name}.every={node.every}: must be ≥ 1")
        if name == "tensorboard":
            if float(node.flush_secs) <= 0:
                raise ConfigError(f"logger.tensorboard.flush_secs={node.flush_secs}: must be > 0")
            require("tensorboard", name)
        elif name == "mlflow":
            mlflow_logger.check(cfg)


def open_loggers(cfg: DictConfig, run_dir: Path, start: int, done: pd.DataFrame | None) -> Loggers:
    """The chosen loggers, opened for a run that goes on at trial `start` with the trials `done` so far
    (a checkpoint's). An opening that fails is one line (ConfigError), before any trial."""
    names = sorted(chosen(cfg), key=lambda name: name != "mlflow")  # a store that may fail first, before any file changes
    trials, opened = int(cfg.trials), []
    rows = rows_of(done) if names and start else []  # as dicts only for a logger that may need them
    try:
        for name in names:
            node = cfg.logger[name]
            if name == "tensorboard":
                opened.append(TensorBoardLogger(node, Path(run_dir), trials, start, rows))
            elif name == "mlflow":
                opened.append(mlflow_logger.MlflowLogger(node, cfg, Path(run_dir), trials, start, rows))
    except BaseException:
        Loggers(opened, trials).close("failed")
        raise
    return Loggers(opened, trials)
