"""Hydra callbacks: checks that must run before Hydra creates any folder."""
from __future__ import annotations

import sys
import tempfile
from pathlib import Path

from hydra.experimental.callback import Callback


class CheckOutputDir(Callback):
    """An unwritable paths.output_dir is one line and exit code 2, not a traceback from Hydra's mkdir."""

    def _check(self, config) -> None:
        out = Path(config.paths.output_dir)
        try:
            out.mkdir(parents=True, exist_ok=True)
            tempfile.TemporaryFile(dir=out).close()
        except OSError as err:
            print(f"error: paths.output_dir={out} cannot be written ({err.strerror}): "
                  "set paths.output_dir to a folder you can write", file=sys.stderr)
            sys.exit(2)

    def on_run_start(self, config, **kwargs) -> None:
        self._check(config)

    def on_multirun_start(self, config, **kwargs) -> None:
        self._check(config)
