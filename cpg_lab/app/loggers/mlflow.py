"""logger=mlflow: a run per job in an MLflow tracking store, one experiment per experiment_name.

The run's id is kept in the run folder (mlflow_run.json): a resumed job goes on in the same MLflow
run, and sends only the (metric, step) pairs that run lacks — those after the last checkpoint were
logged before the stop and are computed again, bit for bit. A folder store is MLflow's file store,
which MLflow 3 refuses unless MLFLOW_ALLOW_FILE_STORE is set: we set it for a folder store only.
"""
from __future__ import annotations

import json
import logging
import os
import time
import urllib.error
import urllib.request
from pathlib import Path

from omegaconf import DictConfig

from cpg_lab import records
from cpg_lab.app.loggers.base import EXTRA, metrics_of, require, wanted
from cpg_lab.app.loggers.tensorboard import EVENTS
from cpg_lab.app.lock import LOCK
from cpg_lab.app.outputs import CHECKPOINT, atomic_write_bytes, ensure_writable
from cpg_lab.config.errors import ConfigError

log = logging.getLogger("cpg_lab")

RUN_FILE = "mlflow_run.json"  # in the run folder: the tracking URI and the MLflow run this job logs to
KEY = "logger.mlflow.tracking_uri"
STATUS = {"stopped": "KILLED", "failed": "FAILED"}
NOT_ARTIFACTS = (CHECKPOINT, LOCK, RUN_FILE)  # learner state and bookkeeping, not something to look at


def tracking_uri(cfg: DictConfig) -> str:
    """The store's URI: by default a folder `mlruns` beside paths.output_dir; a path (/…, ./…, ~/…) is a
    folder store; anything else (http://…, databricks, …) goes to MLflow as written."""
    uri = cfg.logger.mlflow.tracking_uri
    if uri is None:
        return (Path(cfg.paths.output_dir).resolve().parent / "mlruns").as_uri()
    uri = str(uri)
    if uri.startswith(("/", "./", "../", "~")):
        return Path(uri).expanduser().resolve().as_uri()
    return uri


def _folder(uri: str) -> Path | None:
    return Path(urllib.request.url2pathname(uri[len("file://"):])) if uri.startswith("file://") else None


def check(cfg: DictConfig) -> None:
    """Before the run touches its folder: the library is there, and the store can be written or answers."""
    require("mlflow", "mlflow")
    uri = tracking_uri(cfg)
    folder = _folder(uri)
    if folder is not None:
        ensure_writable(folder, KEY)
    elif uri.startswith(("http://", "https://")):
        timeout = float(cfg.logger.mlflow.timeout_s)
        try:
            with urllib.request.urlopen(uri.rstrip("/") + "/health", timeout=timeout):
                pass
        except urllib.error.HTTPError:
            pass  # something answers: whether it is MLflow, its first call says
        except (OSError, ValueError) as err:
            reason = getattr(err, "reason", None) or err
            raise ConfigError(f"{KEY}={uri} cannot be reached ({reason}): start the tracking server, or "
                              "set logger.mlflow.tracking_uri to one that runs (null: a folder store mlruns/ "
                              "beside outputs/)") from None


def _environment(uri: str) -> None:
    if _folder(uri) is not None:
        os.environ.setdefault("MLFLOW_ALLOW_FILE_STORE", "true")
    else:  # a server that goes away mid-run stalls the run for seconds, not MLflow's minutes of retries
        os.environ.setdefault("MLFLOW_HTTP_REQUEST_MAX_RETRIES", "2")
        os.environ.setdefault("MLFLOW_HTTP_REQUEST_TIMEOUT", "20")


def _overrides() -> tuple[dict[str, str], dict[str, str]]:
    """(the job's overrides that name its folder, those that do not), as key → value, from Hydra."""
    from hydra.core.hydra_config import HydraConfig
    from hydra.core.override_parser.overrides_parser import OverridesParser

    if not HydraConfig.initialized():
        return {}, {}
    hydra = HydraConfig.get()
    exclude = set(hydra.job.config.override_dirname.exclude_keys)
    named, other = {}, {}
    for o in OverridesParser.create().parse_overrides(list(hydra.overrides.task)):
        (other if o.key_or_group in exclude else named)[o.key_or_group] = o.get_value_element_as_str()
    return named, other


class MlflowLogger:
    name = "mlflow"

    def __init__(self, node, cfg: DictConfig, run_dir: Path, trials: int, start: int, done: list[dict]):
        uri = tracking_uri(cfg)  # checked by check() before the run touched its folder
        _environment(uri)
        try:
            from mlflow.entities import Metric, Param
            from mlflow.tracking import MlflowClient
        except ImportError as err:
            raise ConfigError(f"logger=mlflow: MLflow does not import ({err}): {EXTRA}") from None
        self._metric = Metric
        self.every, self.trials, self.run_dir = int(node.every), trials, run_dir
        self.artifacts = bool(node.artifacts)
        try:
            self.client = MlflowClient(tracking_uri=uri)
            self.run_id, resumed = self._open(uri, node, cfg, run_dir, start, Param)
            self.logged = self._logged() if resumed else {}
            self._backfill(done[:start])
        except ConfigError:
            raise
        except Exception as err:  # noqa: BLE001 - the store's own words, in one line
            first = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
            raise ConfigError(f"{KEY}={uri}: MLflow could not open this job's run ({first})") from None
        log.info("logging to MLflow: run %s of experiment %r in %s", self.run_id, str(node.experiment), uri)

    def _experiment(self, name: str) -> str:
        found = self.client.get_experiment_by_name(name)
        if found is not None:
            return found.experiment_id
        try:
            return self.client.create_experiment(name)
        except Exception:  # noqa: BLE001 - another job of the sweep made it first
            found = self.client.get_experiment_by_name(name)
            if found is None:
                raise
            return found.experiment_id

    def _open(self, uri, node, cfg, run_dir: Path, start: int, Param) -> tuple[str, bool]:
        """(the MLflow run's id, whether it is the one this job logged to before)."""
        saved_path = run_dir / RUN_FILE
        try:
            saved = json.loads(saved_path.read_text())
        except (OSError, ValueError):
            saved = {}
        old = None
        if saved.get("tracking_uri") == uri and saved.get("run_id"):
            try:
                old = self.client.get_run(saved["run_id"])
            except Exception:  # noqa: BLE001 - gone from the store: a new run
                old = None
            if old is not None and old.info.lifecycle_stage == "deleted":
                old = None
        if old is not None and start > 0:
            self.client.update_run(old.info.run_id, status="RUNNING")
            return old.info.run_id, True
        if old is not None:  # the job starts from its first trial again: one run per job, the new one
            self.client.delete_run(old.info.run_id)
        named, other = _overrides()
        tags = {"run_dir": str(run_dir), "experiment_name": str(cfg.experiment_name),
                "hand": str(cfg.hand.name), "object": str(cfg.object.name), "cpg": str(cfg.cpg.name),
                "learner": str(cfg.learner.name), "seed": str(cfg.seed), "trials": str(cfg.trials),
                **{f"override.{k}": v for k, v in other.items()}, **named}
        run = self.client.create_run(self._experiment(str(node.experiment)), run_name=run_dir.name, tags=tags)
        if named:
            self.client.log_batch(run.info.run_id, params=[Param(k, v) for k, v in named.items()])
        atomic_write_bytes(saved_path, (json.dumps({"tracking_uri": uri, "run_id": run.info.run_id,
                                                    "experiment_id": run.info.experiment_id}) + "\n").encode())
        return run.info.run_id, False

    def _logged(self) -> dict[str, int]:
        """The last step the run has of each metric (a kill may fall between two metrics of a step)."""
        run = self.client.get_run(self.run_id)
        return {key: max((m.step for m in self.client.get_metric_history(self.run_id, key)), default=-1)
                for key in run.data.metrics}

    def _backfill(self, rows: list[dict]) -> None:
        """The trials before the resumed one that the run lacks (none, unless it was cut short or the
        logger is new to this job)."""
        for row in rows:
            step = int(row[records.TRIAL])
            if wanted(self.every, self.trials, step, row):
                self.log(step, metrics_of(row))

    def log(self, step: int, values: dict[str, float]) -> None:
        now = int(time.time() * 1000)
        metrics = [self._metric(k, v, now, step) for k, v in values.items() if step > self.logged.get(k, -1)]
        if metrics:
            self.client.log_batch(self.run_id, metrics=metrics, synchronous=True)

    def checkpointed(self) -> None:
        pass  # every log call is written before it returns

    def finish(self, result: dict) -> None:
        """result.json's figures (final_*, wall_time_s) as the run's last metrics; the folder's files as
        its artifacts where asked; the run marked finished."""
        figures = {k: v for k, v in result.items() if (k.startswith("final_") or k == "wall_time_s")
                   and isinstance(v, (int, float)) and not isinstance(v, bool) and v == v}
        by_object = result.get("final_reward_eval_by_object") or {}
        if len(by_object) > 1:  # a curriculum's; one object's is final_reward_eval
            figures.update({f"final_reward_eval.{obj}": float(v) for obj, v in by_object.items()})
        now, step = int(time.time() * 1000), int(result["trials"]) - 1
        self.client.log_batch(self.run_id, metrics=[self._metric(k, float(v), now, step) for k, v in figures.items()],
                              synchronous=True)
        if self.artifacts:
            for path in sorted(p for p in self.run_dir.rglob("*") if p.is_file()):
                rel = path.relative_to(self.run_dir)
                if rel.name in NOT_ARTIFACTS or rel.name.startswith(EVENTS) or rel.name.endswith(".tmp"):
                    continue
                self.client.log_artifact(self.run_id, str(path), str(rel.parent) if rel.parent != Path(".") else None)
        self.client.set_terminated(self.run_id, "FINISHED")

    def close(self, status: str) -> None:
        self.client.set_terminated(self.run_id, STATUS.get(status, "FAILED"))
