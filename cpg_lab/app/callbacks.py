"""Hydra callbacks: checks that must run before Hydra creates or writes any folder."""
from __future__ import annotations

import os
import sys
from pathlib import Path

from hydra.core.hydra_config import HydraConfig
from hydra.experimental.callback import Callback
from omegaconf import OmegaConf

from cpg_lab.app.loggers import check_loggers
from cpg_lab.app.outputs import ensure_writable, unwritable_run_folder
from cpg_lab.config.errors import ConfigError


def _existing(config, key: str) -> Path | None:
    """The folder config[key] names, if it exists (resolved as Hydra's run_job resolves it next)."""
    try:
        HydraConfig.instance().set_config(config)
        value = OmegaConf.select(config, key)
    except Exception:  # not resolvable yet: Hydra reports it in its own words
        return None
    return Path(value) if value is not None and Path(value).is_dir() else None


class CheckOutputDir(Callback):
    """An unwritable paths.output_dir, or an existing run folder that cannot be written (a read-only
    disk), is one line and exit code 2, not a traceback from Hydra writing .hydra/ or run.log."""

    def _fail(self, err: ConfigError) -> None:
        print(f"error: {err}", file=sys.stderr)
        sys.exit(2)

    def _check(self, config) -> None:
        try:
            ensure_writable(Path(config.paths.output_dir))
        except ConfigError as err:
            self._fail(err)

    def _check_run_folder(self, folder: Path | None) -> None:
        if folder is not None and not os.access(folder, os.W_OK):
            read_only = os.statvfs(folder).f_flag & os.ST_RDONLY
            self._fail(unwritable_run_folder(folder, "read-only file system" if read_only else "no write permission"))

    def on_run_start(self, config, **kwargs) -> None:
        self._check(config)
        self._check_run_folder(_existing(config, "hydra.run.dir"))

    def on_multirun_start(self, config, **kwargs) -> None:
        self._check(config)
        sweep = _existing(config, "hydra.sweep.dir")
        self._check_run_folder(sweep)
        if sweep is not None:  # the jobs' folders of an earlier launch (their names are decided later)
            for job in sorted(p for p in sweep.iterdir() if p.is_dir()):
                self._check_run_folder(job)


class CheckLoggers(Callback):
    """A chosen logger that cannot work (its library missing, a tracking server that does not answer)
    is one line and exit code 2 before Hydra writes into any run folder: an existing one stays as it was."""

    def _check(self, config) -> None:
        try:
            check_loggers(config)
        except ConfigError as err:
            print(f"error: {err}", file=sys.stderr)
            sys.exit(2)

    def on_run_start(self, config, **kwargs) -> None:
        self._check(config)

    def on_multirun_start(self, config, **kwargs) -> None:
        self._check(config)
