"""conf/ composed by Hydra as run.py composes it, for code that builds runs without the app (tests,
benchmarks, scripts), and the check run.py makes before Hydra starts: a key no schema has is
refused in one line naming it and the allowed keys (docs/app.md, "Errors")."""
from __future__ import annotations

import copy
import functools
from pathlib import Path
from typing import Iterable, Sequence

from omegaconf import DictConfig, OmegaConf

from cpg_lab.config.errors import ConfigError
from cpg_lab.config.schema import ENGINES, check_keys, register_configs

PROJECT_ROOT = Path(__file__).resolve().parents[2]
CONF = PROJECT_ROOT / "conf"


def compose_config(overrides: Iterable[str] = (), config_name: str | None = "config",
                   conf_dir: Path = CONF) -> DictConfig:
    """conf/config.yaml composed with overrides, as run.py would (the hydra node left out; struct off).

    Each call returns a config of its own. A composition costs Hydra about 0.2 s of reading and
    merging a dozen YAML files, so it is made once per choice of files (the group overrides, `+` and
    `~` ones) while the files under conf_dir are unchanged, and the plain `key=value` overrides are
    then set on a copy as Hydra itself sets them, last and in order (`OmegaConf.update` in struct
    mode: `compose_by_hydra` is the whole composition, for comparison). An override that does not
    apply so is left to Hydra, whose error names it."""
    overrides = tuple(overrides)
    files = _files_state(Path(conf_dir))
    files_chosen, values = _split(overrides, Path(conf_dir))
    if values:
        try:
            return _with_values(_composed(files_chosen, config_name, str(conf_dir), files), values)
        except ConfigError:
            raise
        except Exception:  # noqa: BLE001 - composed again below, by Hydra, which says what is wrong
            pass
    return copy.deepcopy(_composed(overrides, config_name, str(conf_dir), files))


def compose_by_hydra(overrides: Iterable[str] = (), config_name: str | None = "config",
                     conf_dir: Path = CONF) -> DictConfig:
    """Hydra's own composition of conf/ with every override: what compose_config returns."""
    from hydra import compose, initialize_config_dir

    register_configs()
    with initialize_config_dir(config_dir=str(conf_dir), version_base="1.3"):
        cfg = compose(config_name=config_name, overrides=list(overrides))
    OmegaConf.set_struct(cfg, False)
    return cfg


def _files_state(folder: Path) -> tuple:
    """What a composition read from the folder depends on: its files' paths, sizes and change times."""
    return tuple(sorted((str(p), st.st_size, st.st_mtime_ns) for p in folder.rglob("*")
                        if p.is_file() and (st := p.stat())))


@functools.lru_cache(maxsize=256)
def _composed(overrides: tuple[str, ...], config_name: str | None, conf_dir: str, _files: tuple) -> DictConfig:
    return compose_by_hydra(overrides, config_name, Path(conf_dir))


def _is_group(key: str, conf_dir: Path) -> bool:
    """Whether `key` names a config group: a folder of conf_dir, one of the schema's, Hydra's."""
    from hydra.core.config_store import ConfigStore

    root = key.split("/")[0].split(".")[0]
    return "/" in key or root == "hydra" or ("." not in key and ((conf_dir / key).is_dir()
                                                                  or key in ConfigStore.instance().repo))


def _split(overrides: tuple[str, ...], conf_dir: Path) -> tuple[tuple[str, ...], list]:
    """(the overrides that choose files, the parsed plain `key=value` ones); an override that cannot
    be parsed goes with the first, to Hydra."""
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.core.override_parser.types import OverrideType

    try:
        parsed = OverridesParser.create().parse_overrides(list(overrides))
    except Exception:  # noqa: BLE001 - Hydra reports it
        return overrides, []
    files, values = [], []
    for line, o in zip(overrides, parsed):
        plain = o.type == OverrideType.CHANGE and o.package is None and not o.is_sweep_override() \
            and not _is_group(o.key_or_group, conf_dir)
        (values if plain else files).append(o if plain else line)
    return tuple(files), values


def _with_values(base: DictConfig, values: list) -> DictConfig:
    """A copy of `base` with the plain overrides set as Hydra sets them; raises where one does not
    apply (a key not there, a config group's node, a wrong type)."""
    cfg = copy.deepcopy(base)
    OmegaConf.set_struct(cfg, True)
    for o in values:
        key = o.key_or_group
        refuse_other_engine(cfg, key)
        if "." not in key and OmegaConf.is_dict(OmegaConf.select(cfg, key, throw_on_missing=False)):
            raise ValueError(f"{key}: a config group's node, chosen by Hydra")
        OmegaConf.update(cfg, key, o.value(), merge=True)
    OmegaConf.set_struct(cfg, False)
    return cfg


def other_engine_error(other: str, engine: str, drop: str) -> ConfigError:
    """The one line for a setting of `other` engine given to a run of `engine`."""
    return ConfigError(f"physics.{other} holds {other}'s settings, not used by {engine}: drop {drop}, or run "
                       f"with physics={other}")


def refuse_other_engine(cfg: DictConfig, key: str) -> None:
    """ConfigError where `key` sets a setting of an engine the config does not run (its node unset)."""
    for other in ENGINES:
        if key.startswith(f"physics.{other}.") and OmegaConf.select(cfg, f"physics.{other}", default=None) is None:
            raise other_engine_error(other, OmegaConf.select(cfg, "physics.engine", default="pybullet"), key)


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
    except ConfigError:
        raise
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


def config_on_object(cfg: DictConfig, obj) -> DictConfig:
    """The run's config with one of its curriculum's objects (`obj`, its node) in place of cfg.object:
    what that object's simulation is built from."""
    one = cfg.copy()
    # resolved first: its values may name the run's object (the hinge, conf/experiment/across_objects.yaml)
    one.object = OmegaConf.merge(one.object, OmegaConf.to_container(obj, resolve=True))
    return one
