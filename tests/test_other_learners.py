"""CMA-ES and random search on the ask/tell protocol: the synthetic task, determinism, exact
checkpoints (mid-population too), errors, and real runs through the app."""
import functools
import math
import pickle
from pathlib import Path

import cma
import numpy as np
import pandas as pd
import pytest
from omegaconf import OmegaConf

from conftest import at_trial, compose_config, interrupt
from cpg_lab.learners import Learner, build_learner, input_code
from test_actor_critic import X, network, parameter_task

CONF = Path(__file__).resolve().parents[1] / "conf"
TRIALS = 2000
X2 = input_code(0.028, "cube", max_size=0.036)


@functools.lru_cache(maxsize=None)
def _composed_learner(name):
    return compose_config([f"learner={name}"]).learner


def learner_cfg(name, **overrides):
    """conf/learner/<name>.yaml as Hydra composes it (on its schema), with overrides set."""
    cfg = _composed_learner(name).copy()
    for key, value in overrides.items():
        OmegaConf.update(cfg, key, value)
    return cfg


def build(name, n=12, seed=0, trials=TRIALS, **overrides):
    return build_learner(learner_cfg(name, **overrides), n, 10, trials, seed)


def reward_of(y):
    return float(np.sin(7 * y).sum())                   # a reward that depends on every output


def run(learner, trials, x=X):
    proposals = []
    for _ in range(trials):
        proposals.append(learner.ask(x))
        learner.tell(reward_of(proposals[-1]))
    return np.array(proposals)


# ---------------------------------------------------------------------- the synthetic task
def solve(name, net, seed, trials=TRIALS):
    error, reward = parameter_task(net, seed)
    learner = build(name, net.n_outputs, seed, trials)
    start = error(learner.greedy(X))
    rewards = []
    for _ in range(trials):
        rewards.append(reward(learner.ask(X)))
        learner.tell(rewards[-1])
    return start, error(learner.greedy(X)), rewards


@pytest.mark.parametrize("cpg", ["S", "M", "C", "H"])
def test_cma_es_reaches_a_known_optimum_within_2000_trials(cpg):
    net = network(cpg)
    for seed in range(3):
        start, final, rewards = solve("cma_es", net, seed)
        assert start > 0.15                                   # x0 = 0.5 is far from the optimum
        assert final < 0.01, f"{cpg} seed {seed}: RMS distance to the optimum {final:.4f}"
        assert np.mean(rewards[-100:]) > 0.999                # the proposals too: 1 is the optimum


def test_random_search_is_a_floor_cma_es_beats_on_the_12_output_task():
    net = network("C")
    assert net.n_outputs == 12
    for seed in range(3):
        start, rs_final, rs_rewards = solve("random_search", net, seed)
        _, cma_final, _ = solve("cma_es", net, seed)
        assert rs_final < start                               # its best sample does improve …
        assert rs_final > 0.05 and rs_final > 10 * cma_final, (rs_final, cma_final)   # … not much
        assert abs(np.mean(rs_rewards[-500:]) - np.mean(rs_rewards[:500])) < 0.15  # it never learns


# ---------------------------------------------------------------------- the protocol
@pytest.mark.parametrize("name", ["cma_es", "random_search"])
def test_proposals_are_in_the_unit_box_and_greedy_changes_nothing(name):
    learner = build(name, 6, seed=1)
    assert isinstance(learner, Learner)
    ys = run(learner, 300)
    assert ys.shape == (300, 6) and np.all((ys >= 0) & (ys <= 1))
    before = pickle.dumps(learner.state_dict())
    a, b = learner.greedy(X), learner.greedy(X)
    np.testing.assert_array_equal(a, b)
    assert a.shape == (6,) and np.all((a >= 0) & (a <= 1))
    assert pickle.dumps(learner.state_dict()) == before


def test_random_search_samples_uniformly_and_greedy_is_the_best_sample():
    learner = build("random_search", 12, seed=2)
    assert np.all(learner.greedy(X) == 0.5) and learner.noise_amplitude == 0.5
    ys, rewards, infos = [], [], []
    for _ in range(2000):
        ys.append(learner.ask(X))
        rewards.append(reward_of(ys[-1]))
        infos.append(learner.tell(rewards[-1]))
    ys = np.array(ys)
    assert abs(ys.mean() - 0.5) < 0.01 and ys.min() < 0.001 and ys.max() > 0.999
    assert abs(ys.std() - math.sqrt(1 / 12)) < 0.01
    best = int(np.argmax(rewards))
    np.testing.assert_array_equal(learner.greedy(X), ys[best])
    assert math.isnan(infos[0]["evaluation"]) and math.isnan(infos[0]["td"])
    assert infos[-1]["evaluation"] == max(rewards[:-1])
    assert infos[-1]["td"] == pytest.approx(rewards[-1] - max(rewards[:-1]))


def test_cma_es_serves_a_population_one_candidate_per_trial():
    learner = build("cma_es", 6, seed=3, popsize=5)
    assert learner.noise_amplitude == 0.25 and np.all(learner.greedy(X) == 0.5)
    generations, sigmas = [], []
    for _ in range(50):
        sigmas.append(learner.noise_amplitude)
        y = learner.ask(X)
        info = learner.tell(reward_of(y))
        generations.append(info["generation"])
        assert info["noise"] == sigmas[-1] and math.isnan(info["td"]) and math.isnan(info["evaluation"])
    assert generations == [g for g in range(10) for _ in range(5)]
    assert all(s == sigmas[g * 5] for g in range(10) for s in sigmas[g * 5:g * 5 + 5])
    assert len(set(sigmas)) == 10                              # σ moves once per generation
    default = build("cma_es", 22, seed=3)
    default.ask(X)
    assert default._optimisers[0].popsize == 4 + int(3 * math.log(22)) == 13


def test_cma_es_proposals_are_plain_cmas_with_that_seed_whatever_numpy_global_rng_does():
    learner = build("cma_es", 6, seed=5)
    es = cma.CMAEvolutionStrategy(np.full(6, 0.5), 0.25,
                                  {"seed": 5, "bounds": [0, 1], "verbose": -9, "verb_log": 0})
    expected = []
    for _ in range(20):
        population = es.ask()
        es.tell(population, [-reward_of(np.asarray(c)) for c in population])
        expected.extend(population)
    got = []
    for _ in range(len(expected)):
        np.random.seed(123)                                    # someone else using numpy's global RNG
        np.random.rand(7)
        got.append(learner.ask(X))
        learner.tell(reward_of(got[-1]))
    assert np.array_equal(np.array(got), np.clip(np.array(expected), 0, 1))


@pytest.mark.parametrize("name", ["cma_es", "random_search"])
def test_same_seed_same_proposals_bit_for_bit(name):
    a = run(build(name, 22, seed=5), 300)
    b = run(build(name, 22, seed=5), 300)
    c = run(build(name, 22, seed=6), 300)
    d = run(build(name, 22, seed=5, seed_offset=1), 300)
    assert np.array_equal(a, b) and not np.array_equal(a, c) and not np.array_equal(a, d)


@pytest.mark.parametrize("name", ["cma_es", "random_search"])
def test_one_optimiser_per_input_code(name):
    alone = run(build(name, 6, seed=4), 100)
    mixed = build(name, 6, seed=4)
    first = []
    for _ in range(100):
        first.extend(run(mixed, 1, X))
        run(mixed, 1, X2)
    if name == "cma_es":                                       # each code its own CMA-ES run
        assert np.array_equal(np.array(first), alone)
        assert not np.array_equal(mixed.greedy(X), mixed.greedy(X2))
    else:                                                      # one sample stream, a best per code
        assert not np.array_equal(np.array(first), alone)
        assert reward_of(mixed.greedy(X)) == pytest.approx(max(reward_of(y) for y in first))
    unseen = input_code(0.036, "sphere", 0.036)
    assert np.all(mixed.greedy(unseen) == 0.5)


# ---------------------------------------------------------------------- checkpoints
# n = 12: cma's population has 11 candidates; 198 trials end generation 18, 203 is 5 into the next.
@pytest.mark.parametrize("name", ["cma_es", "random_search"])
@pytest.mark.parametrize("stop_at, mid_trial", [(198, False), (203, False), (203, True), (0, True)])
def test_save_restore_continue_equals_never_stopping(name, stop_at, mid_trial):
    straight = build(name, 12, seed=7)
    expected = run(straight, 400)

    first = build(name, 12, seed=7)
    got = list(run(first, stop_at))
    if mid_trial:                                              # checkpoint between ask and tell
        got.append(first.ask(X))
    blob = pickle.dumps(first.state_dict())
    resumed = build(name, 12, seed=999)                         # the seed must not matter
    resumed.load_state_dict(pickle.loads(blob))
    assert resumed.trial == first.trial and resumed.noise_amplitude == first.noise_amplitude
    if mid_trial:
        resumed.tell(reward_of(got[-1]))
    got.extend(run(resumed, 400 - len(got)))
    assert np.array_equal(np.array(got), expected)
    assert np.array_equal(resumed.greedy(X), straight.greedy(X))
    assert resumed.noise_amplitude == straight.noise_amplitude


@pytest.mark.parametrize("name", ["cma_es", "random_search"])
def test_state_dict_is_a_copy(name):
    learner = build(name, 3, seed=8)
    run(learner, 30)
    state = learner.state_dict()
    continued = run(learner, 30)
    learner.load_state_dict(state)
    assert np.array_equal(run(learner, 30), continued)


# ---------------------------------------------------------------------- errors
@pytest.mark.parametrize("overrides, message", [
    ({"sigma0": 0.0}, r"learner\.sigma0 must be > 0"),
    ({"sigma0": -0.1}, r"learner\.sigma0 must be > 0"),
    ({"sigma0": float("nan")}, r"learner\.sigma0 must be > 0"),
    ({"popsize": 1}, r"learner\.popsize must be an integer >= 2"),
    ({"popsize": 2.5}, r"learner\.popsize must be an integer >= 2"),
    ({"x0": 1.5}, r"learner\.x0 must be in \[0, 1\]"),
    ({"x0": [0.5, 0.5]}, r"learner\.x0 must be a number or a list of 3 numbers"),
    ({"options": {"seed": 3}}, r"learner\.options\.seed: set by the learner"),
    ({"options": {"bounds": [0, 2]}}, r"learner\.options\.bounds: set by the learner"),
    ({"options": {"not_an_option": 1}}, r"learner\.options\.not_an_option: not a cma option"),
])
def test_bad_cma_es_config_is_refused_at_build_time_naming_the_key(overrides, message):
    with pytest.raises(ValueError, match=message) as err:
        build("cma_es", 3, **overrides)
    assert "\n" not in str(err.value)


def test_cma_options_pass_through():
    learner = build("cma_es", 6, popsize=4, options={"CMA_diagonal": True})
    run(learner, 8)
    assert learner._optimisers[0].es.opts["CMA_diagonal"] is True


@pytest.mark.parametrize("name", ["cma_es", "random_search"])
@pytest.mark.parametrize("bad", [float("nan"), float("inf")])
def test_a_non_finite_reward_names_the_trial(name, bad):
    learner = build(name, 3)
    run(learner, 17)
    learner.ask(X)
    with pytest.raises(ValueError, match=r"reward at trial 17 is"):
        learner.tell(bad)


@pytest.mark.parametrize("name", ["cma_es", "random_search"])
def test_protocol_mistakes_are_refused(name):
    learner = build(name, 3)
    with pytest.raises(RuntimeError, match=r"tell\(\) without ask"):
        learner.tell(1.0)
    learner.ask(X)
    with pytest.raises(RuntimeError, match="twice"):
        learner.ask(X)
    with pytest.raises(ValueError, match=r"shape \(10,\)"):
        build(name, 3).ask(np.zeros(9))
    with pytest.raises(ValueError, match="n_outputs"):
        build(name, 4).load_state_dict(learner.state_dict())
    with pytest.raises(ValueError, match="name"):
        build("actor_critic", 3).load_state_dict(learner.state_dict())


# ---------------------------------------------------------------------- through the app, with physics
@pytest.mark.parametrize("name", ["cma_es", "random_search"])
def test_the_app_runs_it(name, tmp_path):
    from cpg_lab.app.experiment import run_experiment
    cfg = compose_config([f"learner={name}", "trials=8", "task.steps=30"])
    result = run_experiment(cfg, tmp_path)
    trials = pd.read_parquet(tmp_path / "trials.parquet")
    assert len(trials) == 8 and list(trials["trial"]) == list(range(8))
    assert (tmp_path / "result.json").is_file() and result["learner"] == name
    assert np.isfinite(trials["reward"]).all() and np.isfinite(result["final_reward_eval"])


def test_an_interrupted_cma_es_run_resumes_mid_population_exactly(tmp_path, monkeypatch):
    from cpg_lab.app import experiment
    overrides = ["learner=cma_es", "trials=20", "task.steps=30", "checkpoint_every=5"]
    experiment.run_experiment(compose_config(overrides), tmp_path / "straight")

    at_trial(monkeypatch, 7, interrupt)
    with pytest.raises(KeyboardInterrupt):                     # checkpoint at 5: H's population is 13
        experiment.run_experiment(compose_config(overrides), tmp_path / "resumed")
    assert not (tmp_path / "resumed" / "result.json").exists()
    monkeypatch.undo()
    experiment.run_experiment(compose_config(overrides), tmp_path / "resumed")
    pd.testing.assert_frame_equal(pd.read_parquet(tmp_path / "resumed" / "trials.parquet"),
                                  pd.read_parquet(tmp_path / "straight" / "trials.parquet"))
