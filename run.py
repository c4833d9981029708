"""python run.py [overrides] [-m]: one run, or a sweep, of the paper's experiment (README.md)."""
from __future__ import annotations

import sys
from pathlib import Path

import hydra
from hydra.core.hydra_config import HydraConfig
from hydra.types import RunMode
from omegaconf import DictConfig

from cpg_lab.app.experiment import run_experiment
from cpg_lab.app.loggers import check_logger_choice
from cpg_lab.app.lock import RunLocked
from cpg_lab.app.stops import RunStopped
from cpg_lab.config.compose import check_command_keys
from cpg_lab.config.errors import ConfigError
from cpg_lab.config.schema import register_configs
from cpg_lab.sim.diverged import PhysicsDiverged


register_configs()


def flags_first(argv: list[str]) -> list[str]:
    """Hydra's parser wants -m before the overrides; `run.py a=1 -m b=1,2` (the README's form) works too."""
    flags = [a for a in argv[1:] if a in ("-m", "--multirun")]
    return argv[:1] + flags + [a for a in argv[1:] if a not in flags]


@hydra.main(config_path="conf", config_name="config", version_base="1.3")
def main(cfg: DictConfig) -> float:
    sweep = HydraConfig.get().mode == RunMode.MULTIRUN
    try:
        result = run_experiment(cfg, Path(HydraConfig.get().runtime.output_dir))
    except RunStopped as err:  # SIGTERM/SIGINT: its line (where to resume) is logged; the sweep stops too
        sys.exit(err.exit_code)
    except RunLocked as err:
        if sweep:  # another process runs this job: skip it, the sweep's other jobs go on
            print(f"skipped: {err}", file=sys.stderr)
            return float("nan")
        print(f"error: {err}", file=sys.stderr)
        sys.exit(2)
    except (ConfigError, PhysicsDiverged) as err:
        print(f"error: {err}", file=sys.stderr)
        if isinstance(err, PhysicsDiverged) and sweep:
            # One run's physics, not the sweep's config: the other jobs go on. The run folder's
            # failed.txt holds this line (scripts/sweep.sh lists them); a single run exits 2.
            return float("nan")
        sys.exit(2)
    return result["final_reward"]


if __name__ == "__main__":
    sys.argv = flags_first(sys.argv)
    try:
        check_command_keys(sys.argv[1:])  # a misspelt key: one line before Hydra starts
        check_logger_choice(sys.argv[1:])  # likewise a logger the group has not
    except ConfigError as err:
        print(f"error: {err}", file=sys.stderr)
        sys.exit(2)
    main()
