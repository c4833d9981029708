"""python run.py [overrides] [-m]: one run, or a sweep, of the paper's experiment (README.md)."""
from __future__ import annotations

import os
import sys
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from cpg_lab.app.experiment import run_experiment
from cpg_lab.config.errors import ConfigError, PhysicsDiverged
from cpg_lab.config.schema import register_configs


def run_id(override_dirname: str) -> str:
    """A run folder's name: its overrides ('defaults' for none), '/' kept out of it."""
    return override_dirname.replace("/", "_") or "defaults"


register_configs()
if not OmegaConf.has_resolver("run_id"):
    OmegaConf.register_new_resolver("run_id", run_id)
    OmegaConf.register_new_resolver("cwd", os.getcwd)


@hydra.main(config_path="conf", config_name="config", version_base="1.3")
def main(cfg: DictConfig) -> float:
    try:
        result = run_experiment(cfg, Path(HydraConfig.get().runtime.output_dir))
    except (ConfigError, PhysicsDiverged) as err:
        print(f"error: {err}", file=sys.stderr)
        sys.exit(2)
    return result["final_reward"]


if __name__ == "__main__":
    main()
