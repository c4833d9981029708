"""CMA-ES (the `cma` package) on the ask/tell protocol: a black-box alternative to the actor-critic.

One CMA-ES optimiser per input code x (the app runs one code per run, so one optimiser), over the
n_outputs values y ∈ [0, 1] (cma's `bounds: [0, 1]`, boundary handling by its BoundTransform).
cma asks for a whole population at a time; this learner serves it one candidate per trial and tells
cma the population (fitness = −reward: cma minimises) when the last candidate's reward is in.

Randomness: cma draws its N(0, 1) numbers through the `randn` option. Left at its default,
np.random.randn, that is numpy's *global* generator, which cma's `seed` option seeds — shared with
any other code, and not saved by pickling the optimiser (a pickled np.random.randn comes back bound
to a detached copy). So each optimiser gets a private np.random.RandomState seeded with the integer
cma's `seed` option would pass to np.random.seed: proposals are bit for bit those of plain
`cma.CMAEvolutionStrategy(x0, sigma0, {'seed': s, 'bounds': [0, 1], ...})` (s ≥ 1; cma reads 0 as
"the time"), yet nothing else can disturb them. A checkpoint holds each optimiser's attributes as
data (cpg_lab/learners/cma_state.py), and its history, to replay the draws from the seed where cma's
version differs.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from cpg_lab.config.schema import CmaEsConfig, typed_learner
from cpg_lab.learners.base import checked_reward
from cpg_lab.learners.cma_state import NotData, restore, snapshot

# Options this learner sets itself; `learner.options` may not override them.
_OWN_OPTIONS = ("bounds", "popsize", "seed", "randn", "verbose", "verb_log", "verb_disp")


class PrivateRandn:
    """cma's `randn(*shape)` on a private RandomState (picklable: its state pickles with it)."""

    def __init__(self, seed: int | list[int]) -> None:
        self.random_state = np.random.RandomState(seed)

    def __call__(self, *shape: int) -> np.ndarray:
        return self.random_state.randn(*shape)


_OWN_CLASSES = (PrivateRandn,)  # the one class of ours inside an optimiser (cma_state: `own`)


class _Optimiser:
    """One CMA-ES run (for one input code): the strategy, the population being served, its fitness."""

    def __init__(self, es: Any) -> None:
        self.es = es
        self.population: list[np.ndarray] | None = None   # es.ask()'s candidates, as returned
        self.fitness: list[float] = []                     # −reward of the candidates told so far
        self.history: list[list[float]] = []               # the fitness of every population told (state_dict)

    @property
    def popsize(self) -> int:
        return int(self.es.popsize)

    def mean(self) -> np.ndarray:
        """The distribution mean mapped into the bounds (cma's result.xfavorite, without the rest)."""
        es = self.es
        return np.asarray(es.gp.pheno(es.mean, into_bounds=es.boundary_handler.repair), dtype=float)


def _plain(value: Any) -> Any:
    try:
        from omegaconf import DictConfig, ListConfig, OmegaConf
        if isinstance(value, (DictConfig, ListConfig)):
            return OmegaConf.to_container(value, resolve=True)
    except ImportError:  # pragma: no cover - omegaconf is a dependency
        pass
    return value


_DEFAULTS = CmaEsConfig()


class CMAES:
    """ask/tell CMA-ES over n_outputs values in [0, 1], one optimiser per input code (module doc)."""

    name = "cma_es"

    def __init__(self, n_outputs: int, n_inputs: int, trials: int, seed: int, *,
                 x0: float | list[float] = _DEFAULTS.x0, sigma0: float = _DEFAULTS.sigma0,
                 popsize: int | None = _DEFAULTS.popsize, options: dict[str, Any] | None = None) -> None:
        """Keyword defaults: CmaEsConfig (cpg_lab/config/schema.py), the one place they are set."""
        import cma  # the optional `learners` extra

        if n_outputs <= 0 or n_inputs <= 0:
            raise ValueError(f"n_outputs and n_inputs must be > 0, got {n_outputs}, {n_inputs}")
        self.n_outputs, self.n_inputs, self.trials = int(n_outputs), int(n_inputs), int(trials)
        try:
            x0_arr = np.asarray(_plain(x0), dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"learner.x0 must be a number or a list of numbers in [0, 1], "
                             f"got {x0!r}") from None
        if x0_arr.ndim == 0:
            x0_arr = np.full(self.n_outputs, float(x0_arr))
        if x0_arr.shape != (self.n_outputs,):
            raise ValueError(f"learner.x0 must be a number or a list of {self.n_outputs} numbers "
                             f"(one per output), got {x0_arr.shape[0] if x0_arr.ndim == 1 else x0_arr.shape}")
        if not np.all(np.isfinite(x0_arr) & (x0_arr >= 0) & (x0_arr <= 1)):
            raise ValueError(f"learner.x0 must be in [0, 1], got {x0_arr.tolist()}")
        try:
            sigma0 = float(sigma0)
        except (TypeError, ValueError):
            raise ValueError(f"learner.sigma0 must be a number > 0, got {sigma0!r}") from None
        if not (math.isfinite(sigma0) and sigma0 > 0):
            raise ValueError(f"learner.sigma0 must be > 0, got {sigma0}; set a positive step size "
                             f"(about a quarter of the [0, 1] range)")
        if popsize is not None:
            if isinstance(popsize, float) and popsize.is_integer():
                popsize = int(popsize)
            if not isinstance(popsize, (int, np.integer)) or isinstance(popsize, bool) or popsize < 2:
                raise ValueError(f"learner.popsize must be an integer >= 2 (or null for cma's default "
                                 f"4 + 3 ln n), got {popsize!r}")
            popsize = int(popsize)
        options = dict(_plain(options) or {})
        known = cma.CMAOptions()
        for key in options:
            if key in _OWN_OPTIONS:
                hint = {"popsize": "set learner.popsize instead",
                        "seed": "cma is seeded from the run seed (+ learner.seed_offset)"}
                raise ValueError(f"learner.options.{key}: set by the learner itself; "
                                 f"{hint.get(key, 'not configurable')}")
            if key not in known:
                raise ValueError(f"learner.options.{key}: not a cma option (see cma.CMAOptions())")
        self.x0, self.sigma0, self.popsize_option = x0_arr, sigma0, popsize
        self.options = options
        self.seed = int(seed) % (2 ** 32)
        self._cma = cma
        self._codes: list[bytes] = []               # input codes in order of first ask
        self._optimisers: list[_Optimiser] = []
        self._last: int | None = None               # the optimiser asked last (noise_amplitude)
        self._pending: int | None = None            # the optimiser whose candidate awaits tell()
        self._pending_sigma = math.nan
        self.trial = 0

    @classmethod
    def from_config(cls, cfg: Any, n_outputs: int, n_inputs: int, trials: int,
                    seed: int) -> "CMAES":
        """Build from a learner node (CmaEsConfig); the run seed is offset by `seed_offset`."""
        c = typed_learner(cfg)
        return cls(n_outputs, n_inputs, trials, int(seed) + c.seed_offset,
                   x0=c.x0, sigma0=c.sigma0, popsize=c.popsize, options=c.options)

    # ------------------------------------------------------------------ optimisers
    def _new_es(self, k: int) -> Any:
        """The k-th input code's CMAEvolutionStrategy; code 0 is seeded with the seed itself."""
        opts = dict(self.options)
        opts.update(bounds=[0.0, 1.0], seed=math.nan, randn=PrivateRandn(
            self.seed if k == 0 else [self.seed, k]), verbose=-9, verb_log=0, verb_disp=0)
        if self.popsize_option is not None:
            opts["popsize"] = self.popsize_option
        return self._cma.CMAEvolutionStrategy(self.x0.copy(), self.sigma0, opts)

    def _key(self, x: Any) -> bytes:
        x = np.asarray(x, dtype=float)
        if x.shape != (self.n_inputs,):
            raise ValueError(f"input x must have shape ({self.n_inputs},), got {x.shape}")
        return np.ascontiguousarray(x).tobytes()

    def _index(self, x: Any, create: bool) -> int | None:
        key = self._key(x)
        if key in self._codes:
            return self._codes.index(key)
        if not create:
            return None
        self._codes.append(key)
        self._optimisers.append(_Optimiser(self._new_es(len(self._codes) - 1)))
        return len(self._codes) - 1

    # ------------------------------------------------------------------ ask / tell
    @property
    def noise_amplitude(self) -> float:
        """cma's global step size σ of the optimiser asked last (sigma0 before the first ask).

        The per-output standard deviation is σ·sqrt(C_jj); σ alone is what is logged."""
        if self._last is None:
            return self.sigma0
        return float(self._optimisers[self._last].es.sigma)

    @property
    def generation(self) -> int:
        """Populations told so far (of the optimiser asked last)."""
        return 0 if self._last is None else int(self._optimisers[self._last].es.countiter)

    def greedy(self, x: Any) -> np.ndarray:
        """The optimiser's current mean, in [0, 1]; x0 for an input code not asked yet."""
        k = self._index(x, create=False)
        y = self.x0 if k is None else self._optimisers[k].mean()
        return np.clip(y, 0.0, 1.0)

    def ask(self, x: Any) -> np.ndarray:
        """The next candidate of the current population (a new population when it is used up)."""
        if self._pending is not None:
            raise RuntimeError(f"ask() called twice without tell() at trial {self.trial}")
        k = self._index(x, create=True)
        opt = self._optimisers[k]
        if opt.population is None:
            opt.population = [np.asarray(c, dtype=float) for c in opt.es.ask()]
            opt.fitness = []
        y = opt.population[len(opt.fitness)]
        self._pending, self._last = k, k
        self._pending_sigma = float(opt.es.sigma)
        return np.clip(y, 0.0, 1.0)

    def tell(self, reward: float) -> dict[str, float]:
        """Record −reward; tell cma the population once every candidate of it has a reward.

        td and evaluation are NaN: CMA-ES ranks rewards and keeps no value estimate."""
        if self._pending is None:
            raise RuntimeError(f"tell() without ask() at trial {self.trial}")
        reward = checked_reward(reward, self.trial)
        opt = self._optimisers[self._pending]
        opt.fitness.append(-reward)
        generation = int(opt.es.countiter)
        if len(opt.fitness) == len(opt.population):
            opt.es.tell(opt.population, opt.fitness)
            opt.history.append(opt.fitness)
            opt.population, opt.fitness = None, []
        told = self.trial
        self.trial += 1
        self._pending = None
        return {"trial": told, "reward": reward, "td": math.nan, "evaluation": math.nan,
                "noise": self._pending_sigma, "generation": generation}

    # ------------------------------------------------------------------ checkpointing
    def state_dict(self) -> dict[str, Any]:
        """Plain data from which load_state_dict() rebuilds every optimiser. Per input code: the
        optimiser's state (`snapshot`: its attributes as data, cpg_lab/learners/cma_state.py; None
        where one cannot be saved so), the population being served (`population`, with `served`
        saying whether it was asked) and the fitness of its candidates told so far (`serving`); the
        fitness of every population told (`told`, one row per generation), from which the optimiser
        is replayed where the snapshot does not serve (another cma version); and a check (`mean`,
        `sigma`, `countiter`) the rebuilt optimiser must pass exactly. Resumes bit for bit, also
        between ask and tell and mid-population."""
        optimisers = []
        for opt in self._optimisers:
            es = opt.es
            try:
                saved = snapshot(es, own=_OWN_CLASSES)
            except NotData:
                saved = None
            served = opt.population is not None
            optimisers.append({
                "snapshot": saved,
                "told": np.array(opt.history, dtype=float).reshape(len(opt.history), opt.popsize),
                "served": served, "serving": np.array(opt.fitness, dtype=float),
                "population": np.array(opt.population if served else [], dtype=float),
                "mean": np.array(es.mean, dtype=float), "sigma": float(es.sigma),
                "countiter": int(es.countiter)})
        return {"name": self.name, "n_outputs": self.n_outputs, "n_inputs": self.n_inputs,
                "trials": self.trials, "trial": self.trial, "cma_version": self._cma.__version__,
                "seed": self.seed, "codes": [np.frombuffer(code, dtype=float).copy() for code in self._codes],
                "optimisers": optimisers, "last": self._last, "pending": self._pending,
                "pending_sigma": float(self._pending_sigma)}

    def _rebuilt(self, k: int, saved: dict[str, Any], cma_version: str | None) -> _Optimiser:
        """Optimiser k from its saved state: the snapshot written onto a fresh optimiser when this is
        the cma that saved it, else the history replayed from the seed (the same draws and updates)."""
        opt = _Optimiser(self._new_es(k))
        told = np.asarray(saved["told"], dtype=float).reshape(-1, opt.popsize)
        if saved.get("snapshot") is not None and cma_version == self._cma.__version__:
            try:
                restore(opt.es, saved["snapshot"], own=_OWN_CLASSES)
            except ValueError as err:
                raise ValueError(f"CMA-ES optimiser {k}: {err}") from None
            except (AttributeError, IndexError, KeyError, TypeError) as err:
                raise ValueError(f"CMA-ES optimiser {k}: its snapshot is damaged ({type(err).__name__})") from None
            opt.history = told.tolist()
            if saved["served"]:
                opt.population = [np.array(c, dtype=float) for c in saved["population"]]
        else:
            for fitness in told:
                population = [np.asarray(c, dtype=float) for c in opt.es.ask()]
                opt.es.tell(population, fitness.tolist())
                opt.history.append(fitness.tolist())
            if saved["served"]:
                opt.population = [np.asarray(c, dtype=float) for c in opt.es.ask()]
        if saved["served"]:
            opt.fitness = np.asarray(saved["serving"], dtype=float).tolist()
        es = opt.es
        if not (int(es.countiter) == int(saved["countiter"]) == len(opt.history)
                and float(es.sigma) == float(saved["sigma"]) and np.array_equal(es.mean, np.asarray(saved["mean"]))):
            raise ValueError(f"rebuilding CMA-ES optimiser {k} did not reproduce its saved state (made with "
                             f"cma {cma_version}, this is cma {self._cma.__version__}): install "
                             f"cma=={cma_version} to resume it")
        return opt

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore a state_dict() exactly; the learner's shape must match, and each rebuilt optimiser
        must have the saved mean, σ and generation bit for bit."""
        for key in ("name", "n_outputs", "n_inputs", "trials"):
            if state.get(key) != getattr(self, key):
                raise ValueError(f"checkpoint {key}={state.get(key)!r} does not match this "
                                 f"learner's {getattr(self, key)!r}")
        codes = [np.ascontiguousarray(np.asarray(c, dtype=float)).tobytes() for c in state["codes"]]
        self.seed = int(state["seed"])  # a replay draws from the seed the history was made with
        self._optimisers = [self._rebuilt(k, saved, state.get("cma_version"))
                            for k, saved in enumerate(state["optimisers"])]
        self._codes = codes
        self._last = None if state["last"] is None else int(state["last"])
        self._pending = None if state["pending"] is None else int(state["pending"])
        self._pending_sigma = float(state["pending_sigma"])
        self.trial = int(state["trial"])
