"""Hydra callbacks: checks that must run before Hydra creates any folder."""
from __future__ import annotations

import sys
from pathlib import Path

from hydra.experimental.callback import Callback

from cpg_lab.app.outputs import ensure_writable
from cpg_lab.config.errors import ConfigError


class CheckOutputDir(Callback):
    """An unwritable paths.output_dir is one line and exit code 2, not a traceback from Hydra's mkdir."""

    def _check(self, config) -> None:
        try:
            ensure_writable(Path(config.paths.output_dir))
        except ConfigError as err:
            print(f"error: {err}", file=sys.stderr)
            sys.exit(2)

    def on_run_start(self, config, **kwargs) -> None:
        self._check(config)

    def on_multirun_start(self, config, **kwargs) -> None:
        self._check(config)
