"""conf/ composed by Hydra as run.py composes it, for code that builds runs without the app (tests,
benchmarks, scripts), and the check run.py makes before Hydra starts: a key no schema has is
refused in one line naming it and the allowed keys (docs/app.md, "Errors")."""
from __future__ import annotations

from pathlib import Path
from typing import Iterable, Sequence

from omegaconf import DictConfig, OmegaConf

from cpg_lab.config.errors import ConfigError
from cpg_lab.config.schema import check_keys, register_configs

PROJECT_ROOT = Path(__file__).resolve().parents[2]
CONF = PROJECT_ROOT / "conf"


def compose_config(overrides: Iterable[str] = (), config_name: str | None = "config",
                   conf_dir: Path = CONF) -> DictConfig:
    """conf/config.yaml composed with overrides, as run.py would (the hydra node left out; struct off)."""
    from hydra import compose, initialize_config_dir

    register_configs()
    with initialize_config_dir(config_dir=str(conf_dir), version_base="1.3"):
        cfg = compose(config_name=config_name, overrides=list(overrides))
    OmegaConf.set_struct(cfg, False)
    return cfg


def first_of_each_sweep(overrides: Sequence[str]) -> list[str]:
    """Command-line overrides with every sweep (`seed=0,1`, `cpg=S,H`) cut to its first value, and
    Hydra's own (hydra.*, hydra/...) left out: one job of the command, to check its keys."""
    from hydra.core.override_parser.overrides_parser import OverridesParser

    out = []
    for override in OverridesParser.create().parse_overrides(list(overrides)):
        if override.key_or_group.startswith("hydra"):
            continue
        if override.is_sweep_override():
            first = next(iter(override.sweep_string_iterator()))
            out.append(f"{override.get_key_element()}={first}")
        else:
            out.append(override.input_line)
    return out


def check_command_keys(argv: Sequence[str]) -> None:
    """Raise ConfigError for a key of the command's overrides that no schema has, with `+` or without.
    Anything else wrong (a group option that does not exist, a value of the wrong type) is left to
    Hydra, whose message already names it."""
    from hydra.errors import ConfigCompositionException
    from omegaconf.errors import ConfigAttributeError, ConfigKeyError

    try:
        overrides = first_of_each_sweep([a for a in argv if "=" in a and not a.startswith("-")])
        cfg = compose_config(overrides)
    except ConfigCompositionException as err:
        cause = err.__cause__
        if isinstance(cause, (ConfigKeyError, ConfigAttributeError)) and "not in" in str(cause):
            _refuse(str(cause.full_key), overrides)
        return
    except Exception:  # noqa: BLE001 - Hydra reports it when it composes the same overrides
        return
    check_keys(cfg)


def _refuse(key: str, overrides: list[str]) -> None:
    """The one-line ConfigError of check_keys for `key`: the command composed without it, `key` added."""
    others = [o for o in overrides if o.partition("=")[0].lstrip("+~") != key]
    try:
        cfg = compose_config(others)
        OmegaConf.update(cfg, key, None, force_add=True)
    except Exception:  # noqa: BLE001 - the key is still named
        cfg = None
    if cfg is not None:
        check_keys(cfg)
    raise ConfigError(f"{key}: no such key; fix its spelling")
