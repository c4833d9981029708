"""A CMA-ES optimiser's state as data (cpg_lab/learners/cma_state.py): complete, restored onto a fresh
optimiser in another Python process to the same proposals, refusing what is not cma's, and the
history replay where no snapshot serves."""
from __future__ import annotations

import functools
import os
import subprocess
import sys
import textwrap
import types

import numpy as np
import pandas as pd
import pytest

from conftest import ROOT, compose_config
from cpg_lab.app.outputs import checkpoint_bytes, read_checkpoint_bytes, to_plain
from cpg_lab.learners import build_learner
from cpg_lab.learners.cma_es import PrivateRandn
from cpg_lab.learners.cma_state import restore, snapshot
from test_run_safety import X, reward_of
from test_run_safety import proposals as play

N = 12  # cma's population: 11 candidates


@functools.lru_cache(maxsize=None)
def learner_cfg():
    return compose_config(["learner=cma_es"]).learner


def build(seed=3):
    return build_learner(learner_cfg(), N, len(X), 400, seed)



def through_a_checkpoint(state: dict) -> dict:
    """state → checkpoint bytes (JSON + arrays) → state, as a run writes and reads it."""
    blob = checkpoint_bytes({"learner": state}, pd.DataFrame({"trial": [0]}).to_parquet())
    return read_checkpoint_bytes(blob)[0]["learner"]


def same(a, b) -> bool:
    """Deep equality of snapshot trees (arrays bit for bit, NaN equal to NaN)."""
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        return type(a) is type(b) and a.dtype == b.dtype and a.shape == b.shape and \
            a.flags.f_contiguous == b.flags.f_contiguous and np.array_equal(a, b, equal_nan=a.dtype.kind == "f")
    if isinstance(a, dict):
        return isinstance(b, dict) and list(a) == list(b) and all(same(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return isinstance(b, list) and len(a) == len(b) and all(same(x, y) for x, y in zip(a, b))
    if isinstance(a, float) and isinstance(b, float) and np.isnan(a) and np.isnan(b):
        return type(a) is type(b)
    return type(a) is type(b) and a == b


def es_after(n_trials):
    learner = build()
    play(learner, n_trials)
    return learner, learner._optimisers[0].es


# -------------------------------------------------------------------- complete
@pytest.mark.parametrize("n_trials", [1, 55, 66, 200])
def test_restored_onto_a_fresh_optimiser_it_snapshots_as_the_original(n_trials):
    """Every attribute saved comes back: the restored optimiser's snapshot equals the original's,
    through a checkpoint's bytes (55: mid-population, 66: at a generation's end)."""
    learner, es = es_after(n_trials)
    saved = snapshot(es, own=(PrivateRandn,))
    to_plain(saved)                                                     # plain data all through
    fresh = build(seed=999)._new_es(0)
    restore(fresh, through_a_checkpoint({"s": saved})["s"], own=(PrivateRandn,))
    assert same(snapshot(fresh, own=(PrivateRandn,)), saved)
    assert fresh.C is fresh.sm.C and fresh.sm.randn is fresh.opts["randn"]   # aliases kept
    assert fresh.sm.randn.random_state.get_state()[1].tolist() == es.sm.randn.random_state.get_state()[1].tolist()


def test_what_is_never_restored_is_what_a_fresh_optimiser_has():
    """opts, inopts and inputargs come from the constructor, not the file: after 200 trials they
    are still what a fresh optimiser of the same options has (the random generator's state aside)."""
    _, es = es_after(200)
    fresh = build()._new_es(0)

    def alike(a, b) -> bool:
        if isinstance(a, PrivateRandn):
            return isinstance(b, PrivateRandn)
        if isinstance(a, dict):
            return isinstance(b, dict) and list(a) == list(b) and all(alike(a[k], b[k]) for k in a)
        if isinstance(a, np.ndarray):
            return np.array_equal(a, b)
        return type(a) is type(b) and (a == b or a != a and b != b)
    for name in ("opts", "inopts", "inputargs"):
        assert alike(getattr(es, name), getattr(fresh, name)), name


# -------------------------------------------------------------------- another process
WRITER = textwrap.dedent("""
    import sys
    import numpy as np
    import pandas as pd
    from cpg_lab.app.outputs import checkpoint_bytes
    from cpg_lab.learners.cma_es import CMAES
    from cpg_lab.learners.input_code import input_code
    x = input_code(0.03, "sphere", 0.05)
    learner = CMAES(12, len(x), 400, 3)  # its defaults: conf/learner/cma_es.yaml's (CmaEsConfig)
    for _ in range(int(sys.argv[1])):
        learner.tell(float(np.sin(5 * learner.ask(x)).sum()))
    rows = pd.DataFrame({"trial": [0]}).to_parquet()
    sys.stdout.buffer.write(checkpoint_bytes({"learner": learner.state_dict()}, rows))
""")


def hash_seed_unlike_this_process() -> str:
    """A PYTHONHASHSEED under which hash() of bytes differs from this process's."""
    for seed in ("1", "2"):
        probe = subprocess.run([sys.executable, "-c", "print(hash(b'probe'))"], capture_output=True, text=True,
                               env={**os.environ, "PYTHONHASHSEED": seed}, check=True)
        if int(probe.stdout) != hash(b"probe"):
            return seed
    raise AssertionError("no PYTHONHASHSEED found that differs from this process's")


@pytest.mark.slow  # another Python process
@pytest.mark.parametrize("stop_at", [57])
def test_a_snapshot_from_another_python_process_resumes_mid_population_bit_for_bit(stop_at):
    """cma keys the candidates it sent by hash() of their bytes, which differs between processes:
    a checkpoint written by another process, mid-population (57 = 5 generations + 2 of 11), resumes
    to the proposals of never stopping."""
    expected = play(build(), 300)
    env = {**os.environ, "PYTHONHASHSEED": hash_seed_unlike_this_process(),
           "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    written = subprocess.run([sys.executable, "-c", WRITER, str(stop_at)], capture_output=True, env=env,
                             timeout=300, check=True).stdout
    state = read_checkpoint_bytes(written)[0]["learner"]
    assert state["optimisers"][0]["snapshot"] is not None and state["optimisers"][0]["served"]
    resumed = build(seed=999)
    resumed.load_state_dict(state)
    got = expected[:stop_at] + play(resumed, 300 - stop_at)
    assert all(np.array_equal(a, b) for a, b in zip(got, expected))


# -------------------------------------------------------------------- refused
@pytest.mark.parametrize("name", ["subprocess:Popen", "builtins:eval", "os:_wrap_close",
                                  "cma.not_a_module:Thing", "cma.evolution_strategy:fmin"])
def test_a_snapshot_naming_anything_but_a_cma_class_is_refused_unimported(name):
    _, es = es_after(20)
    saved = snapshot(es, own=(PrivateRandn,))
    saved["attrs"]["best"]["object"] = name
    with pytest.raises(ValueError, match="not a class of the cma package"):
        restore(build()._new_es(0), saved, own=(PrivateRandn,))
    assert "cma.not_a_module" not in sys.modules


def test_a_snapshot_naming_another_function_is_refused():
    _, es = es_after(20)
    saved = snapshot(es, own=(PrivateRandn,))
    saved["attrs"]["integer_centering"] = {"callable": "os.system"}
    with pytest.raises(ValueError, match="names the function os.system"):
        restore(build()._new_es(0), saved, own=(PrivateRandn,))


@pytest.mark.parametrize("damage", ["a reference past the end", "attributes not a mapping", "no class"])
def test_a_damaged_snapshot_is_refused_as_a_value_error(damage):
    learner = build()
    play(learner, 30)
    state = learner.state_dict()
    snap = state["optimisers"][0]["snapshot"]
    if damage == "a reference past the end":
        snap["attrs"]["sp0"] = {"ref": 10**6}
    elif damage == "attributes not a mapping":
        snap["attrs"]["best"]["attrs"] = [1, 2]
    else:
        del snap["attrs"]["best"]["object"]
    with pytest.raises(ValueError, match="CMA-ES optimiser 0"):
        build().load_state_dict(state)


def test_a_snapshot_that_does_not_match_its_check_is_refused():
    learner = build()
    play(learner, 30)
    state = learner.state_dict()
    state["optimisers"][0]["sigma"] *= 2
    with pytest.raises(ValueError, match="did not reproduce its saved state"):
        build().load_state_dict(state)


# -------------------------------------------------------------------- the replay, where no snapshot serves
@pytest.mark.parametrize("why", ["no snapshot", "another cma version", "not data"])
def test_without_a_usable_snapshot_the_history_is_replayed_to_the_same_proposals(why, monkeypatch):
    expected = play(build(), 200)
    first = build()
    got = play(first, 57)
    if why == "not data":   # an attribute no snapshot can hold (a bound method): state_dict saves none
        first._optimisers[0].es.extra = types.MethodType(lambda self: None, first)
    state = through_a_checkpoint(first.state_dict())
    if why == "no snapshot":   # as the converter writes it
        state["optimisers"][0]["snapshot"] = None
    elif why == "another cma version":
        state["cma_version"] = "0.0"
        state["optimisers"][0]["snapshot"]["object"] = "cma.gone:Gone"   # would be refused, if read
    assert state["optimisers"][0]["snapshot"] is None or why == "another cma version"
    resumed = build(seed=999)
    resumed.load_state_dict(state)
    got += play(resumed, 200 - 57)
    assert all(np.array_equal(a, b) for a, b in zip(got, expected))


def test_a_replay_that_differs_from_the_saved_state_is_refused_naming_the_cma_version():
    learner = build()
    play(learner, 30)
    state = learner.state_dict()
    state["optimisers"][0]["snapshot"] = None
    told = state["optimisers"][0]["told"]
    told[0] = told[0][::-1]    # another ranking of the first population (CMA-ES reads ranks only)
    with pytest.raises(ValueError, match=r"did not reproduce its saved state .*install cma=="):
        build().load_state_dict(state)
