"""The actor-critic (Eqs 1-8), its input code, its determinism and checkpoints, on tasks without physics."""
import functools
import pickle
from pathlib import Path

import numpy as np
import pytest
from hydra import compose, initialize_config_dir
from omegaconf import OmegaConf

from conftest import compose_config
from cpg_lab.cpg import CPGNetwork
from cpg_lab.learners import Learner, build_learner, input_code
from cpg_lab.learners.actor_critic import ActorCritic, noise_amplitude_at
from cpg_lab.learners.input_code import thermometer_units_on

CONF = Path(__file__).resolve().parents[1] / "conf"
SLOTS = ["FE_I", "AA_I", "FE_T", "ROT_T"]
TRIALS = 5000


@functools.lru_cache(maxsize=None)
def _composed_learner():
    return compose_config().learner


def learner_cfg(**overrides):
    """conf/learner/actor_critic.yaml as Hydra composes it (on its schema), with overrides set."""
    cfg = _composed_learner().copy()
    for key, value in overrides.items():
        OmegaConf.update(cfg, key, value)
    return cfg


@functools.lru_cache(maxsize=None)
def network(name):
    with initialize_config_dir(config_dir=str(CONF), version_base="1.3"):
        return CPGNetwork.from_config(compose(config_name=None, overrides=[f"+cpg={name}"]).cpg,
                                      SLOTS)


X = input_code(0.032, "cylinder", max_size=0.036)


# ---------------------------------------------------------------------- input code
def test_thermometer_code_keeps_the_papers_three_sizes_apart():
    assert [thermometer_units_on(s, 0.036) for s in (0.028, 0.032, 0.036)] == [6, 7, 8]
    assert thermometer_units_on(0.0, 0.036) == 0 and thermometer_units_on(0.05, 0.036) == 8
    x = input_code(0.028, "sphere", 0.036)
    assert x.shape == (10,) and list(x[:8]) == [1] * 6 + [0] * 2


def test_shape_code_and_monotone_size_code():
    assert list(input_code(0.03, "sphere", 0.036)[8:]) == [0, 1]
    assert list(input_code(0.03, "cylinder", 0.036)[8:]) == [1, 0]
    assert list(input_code(0.03, "cube", 0.036)[8:]) == [1, 1]
    codes = [input_code(s, "cube", 0.036)[:8] for s in np.linspace(0, 0.036, 50)]
    on = [c.sum() for c in codes]
    assert on == sorted(on) and all(np.all(c[:int(n)] == 1) and np.all(c[int(n):] == 0)
                                    for c, n in zip(codes, on))
    with pytest.raises(ValueError, match="torus"):
        input_code(0.03, "torus", 0.036)
    with pytest.raises(ValueError, match="input.max_size"):
        input_code(0.03, "cube", 0.0)


# ---------------------------------------------------------------------- exploration
def test_noise_anneals_linearly_over_the_first_60_percent_then_stays():
    n = [noise_amplitude_at(t, 1000, 0.5, 0.05, 0.6) for t in range(1000)]
    assert n[0] == 0.5 and n[300] == pytest.approx(0.275) and n[600] == 0.05 and n[-1] == 0.05
    assert np.all(np.diff(n[:601]) < 0) and np.all(np.array(n[600:]) == 0.05)


def test_ask_adds_uniform_noise_within_the_amplitude_and_clips():
    learner = build_learner(learner_cfg(), 12, 10, TRIALS, seed=0)
    assert isinstance(learner, Learner)
    deltas = []
    for _ in range(300):
        n, y = learner.noise_amplitude, learner.greedy(X)
        y_noisy = learner.ask(X)
        assert np.all((y_noisy >= 0) & (y_noisy <= 1))
        unclipped = (y_noisy > 0) & (y_noisy < 1)
        deltas.extend((y_noisy - y)[unclipped] / n)
        assert np.all(np.abs(y_noisy - y) <= n + 1e-12)
        learner.tell(0.0)
    deltas = np.array(deltas)
    assert deltas.min() < -0.9 and deltas.max() > 0.9 and abs(deltas.mean()) < 0.05


def test_greedy_is_noise_free_and_changes_nothing():
    learner = build_learner(learner_cfg(), 5, 10, TRIALS, seed=1)
    before = pickle.dumps(learner.state_dict())
    a, b = learner.greedy(X), learner.greedy(X)
    np.testing.assert_array_equal(a, b)
    assert pickle.dumps(learner.state_dict()) == before


# ---------------------------------------------------------------------- the learning rule
def test_one_update_by_hand_against_eqs_6_to_8():
    learner = build_learner(learner_cfg(eta_actor=0.3, eta_critic=0.2), 4, 10, 100, seed=2)
    state = learner.state_dict()
    state["actor_weights"] = np.random.default_rng(9).normal(0, 1.0, (4, 10))
    state["actor_weights"][0] = 2.0                       # y_0 ≈ 1: its y^N gets clipped at 1
    state["critic_weights"] = np.random.default_rng(10).normal(0, 0.1, 10)
    learner.load_state_dict(state)
    w, v = state["actor_weights"].copy(), state["critic_weights"].copy()
    x = input_code(0.036, "cube", 0.036)                  # all 10 inputs on

    y_noisy = learner.ask(x)
    y = 1 / (1 + np.exp(-(w @ x)))                        # Eqs 1-2
    assert y_noisy[0] == 1.0 and y[0] < 1.0               # the clip is what Eq 8 must see
    reward = 0.7
    info = learner.tell(reward)

    e = sum(v[i] * x[i] for i in range(10))               # Eq 6
    td = reward - e
    assert info["evaluation"] == pytest.approx(e) and info["td"] == pytest.approx(td)
    expected_v = np.array([v[i] + 0.2 * td * x[i] for i in range(10)])                     # Eq 7
    expected_w = np.array([[w[j, i] + 0.3 * td * (y_noisy[j] - y[j]) * y[j] * (1 - y[j]) * x[i]
                            for i in range(10)] for j in range(4)])                        # Eq 8
    after = learner.state_dict()
    np.testing.assert_allclose(after["critic_weights"], expected_v, rtol=1e-12)
    np.testing.assert_allclose(after["actor_weights"], expected_w, rtol=1e-12)
    assert after["trial"] == 1 and info["noise"] == 0.5


def test_the_critic_learns_the_mean_reward():
    learner = build_learner(learner_cfg(), 3, 10, 2000, seed=3)
    for _ in range(2000):
        learner.ask(X)
        info = learner.tell(0.8)
    assert info["evaluation"] == pytest.approx(0.8, abs=1e-6)


# ---------------------------------------------------------------------- a task it must solve
def parameter_task(net, seed):
    """Reward 1 − 10 · mean squared distance to a known optimum p*, in units of each range."""
    y_star = np.random.default_rng(100 + seed).uniform(0.1, 0.9, net.n_outputs)
    lo, hi = net.decode(np.zeros(net.n_outputs)), net.decode(np.ones(net.n_outputs))
    names = list(lo)
    span = np.array([1.0 if n.startswith("gate.") else hi[n] - lo[n] for n in names])
    p_star = np.array([net.decode(y_star)[n] for n in names])

    def error(y):
        d = net.decode(y)
        return np.sqrt(np.mean(((np.array([d[n] for n in names]) - p_star) / span) ** 2))

    return error, lambda y: 1.0 - 10.0 * error(y) ** 2


@pytest.mark.parametrize("name", ["S", "M", "C", "H"])
def test_reward_rises_to_near_a_known_optimum_within_5000_trials(name):
    net = network(name)
    for seed in range(3):
        error, reward = parameter_task(net, seed)
        learner = build_learner(learner_cfg(), net.n_outputs, 10, TRIALS, seed)
        start = error(learner.greedy(X))
        rewards = []
        for _ in range(TRIALS):
            rewards.append(reward(learner.ask(X)))
            learner.tell(rewards[-1])
        final = error(learner.greedy(X))
        assert start > 0.15                                    # it did start far away
        assert final < 0.05, f"{name} seed {seed}: RMS distance to the optimum {final:.3f}"
        assert np.mean(rewards[-TRIALS // 20:]) > np.mean(rewards[:TRIALS // 20]) + 0.3


# ---------------------------------------------------------------------- determinism, checkpoints
def run(learner, trials):
    proposals = []
    for _ in range(trials):
        y = learner.ask(X)
        proposals.append(y)
        learner.tell(float(np.sin(7 * y).sum()))            # a reward that depends on y
    return np.array(proposals)


def test_same_seed_same_proposals_bit_for_bit():
    a = run(build_learner(learner_cfg(), 22, 10, 1000, seed=5), 300)
    b = run(build_learner(learner_cfg(), 22, 10, 1000, seed=5), 300)
    c = run(build_learner(learner_cfg(), 22, 10, 1000, seed=6), 300)
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    d = run(build_learner(learner_cfg(seed_offset=1), 22, 10, 1000, seed=5), 300)
    assert not np.array_equal(a, d)


@pytest.mark.parametrize("mid_trial", [False, True])
def test_save_restore_continue_equals_never_stopping(mid_trial):
    straight = build_learner(learner_cfg(), 12, 10, 1000, seed=7)
    expected = run(straight, 400)

    first = build_learner(learner_cfg(), 12, 10, 1000, seed=7)
    got = list(run(first, 200))
    if mid_trial:                                            # checkpoint between ask and tell
        got.append(first.ask(X))
    blob = pickle.dumps(first.state_dict())
    resumed = build_learner(learner_cfg(), 12, 10, 1000, seed=999)   # the seed must not matter
    resumed.load_state_dict(pickle.loads(blob))
    if mid_trial:
        resumed.tell(float(np.sin(7 * got[-1]).sum()))
    got.extend(run(resumed, 400 - len(got)))
    assert np.array_equal(np.array(got), expected)
    assert np.array_equal(resumed.state_dict()["actor_weights"], straight.state_dict()["actor_weights"])
    assert np.array_equal(resumed.state_dict()["critic_weights"], straight.state_dict()["critic_weights"])


def test_state_dict_is_a_copy():
    learner = build_learner(learner_cfg(), 3, 10, 100, seed=8)
    state = learner.state_dict()
    state["actor_weights"][:] = 123.0
    assert not np.any(learner.state_dict()["actor_weights"] == 123.0)


# ---------------------------------------------------------------------- errors
@pytest.mark.parametrize("key", ["eta_actor", "eta_critic"])
@pytest.mark.parametrize("value", [0.0, -0.1])
def test_a_learning_rate_not_above_zero_is_refused_at_build_time(key, value):
    with pytest.raises(ValueError, match=rf"learner\.{key} must be > 0"):
        build_learner(learner_cfg(**{key: value}), 3, 10, 100, seed=0)


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -float("inf")])
def test_a_non_finite_reward_names_the_trial(bad):
    learner = build_learner(learner_cfg(), 3, 10, 100, seed=0)
    run(learner, 17)
    learner.ask(X)
    with pytest.raises(ValueError, match=r"reward at trial 17 is"):
        learner.tell(bad)


def test_other_mistakes_are_refused_clearly():
    with pytest.raises(ValueError, match=r"learner\.name: unknown learner 'sgd'"):
        build_learner(learner_cfg(name="sgd"), 3, 10, 100, seed=0)
    with pytest.raises(ValueError, match=r"learner\.init\.actor\.distribution"):
        build_learner(learner_cfg(**{"init.actor.distribution": "cauchy"}), 3, 10, 100, seed=0)
    learner = build_learner(learner_cfg(), 3, 10, 100, seed=0)
    with pytest.raises(RuntimeError, match="tell\\(\\) without ask"):
        learner.tell(1.0)
    with pytest.raises(ValueError, match=r"shape \(10,\)"):
        learner.ask(np.zeros(9))
    other = ActorCritic(4, 10, 100, seed=0)
    with pytest.raises(ValueError, match="n_outputs"):
        other.load_state_dict(learner.state_dict())
