"""Every config group is typed (cpg_lab/config/schema.py): a key no schema has is refused in one
line naming it and the allowed keys, whether it is set (`key=1`) or added (`+key=1`)."""
from __future__ import annotations

import subprocess
import sys

import pytest
from omegaconf import OmegaConf

from conftest import ROOT, compose_config
from cpg_lab.config.compose import check_command_keys, compose_by_hydra
from cpg_lab.config.errors import ConfigError
from cpg_lab.config.schema import ActorCriticConfig, CpgConfig, typed_learner
from cpg_lab.learners.actor_critic import ActorCritic

# group → (a misspelt key in it, the start of the allowed keys the error lists, extra overrides)
GROUPS = {
    "": ("trails", "hand, object, controller", []),
    "hand": ("hand.scael", "name, urdf, scale", []),
    "hand.thumb": ("hand.thumb.oposition", "opposition, fixed_opposition_deg", []),
    "object": ("object.hinge_frcition", "name, shape, size", []),
    "controller": ("controller.gain_scal", "control_dt, gain_scale", []),
    "task": ("task.step", "direction, ", []),
    "curriculum": ("curriculum.held", "objects, held_out", []),
    "paths": ("paths.output", "root_dir, output_dir", []),
    "cpg": ("cpg.initial_phse", "name, selector, shared_frequency", []),
    "cpg.constants": ("cpg.constants.aa", "a, b, w", []),
    "cpg.experts": ("cpg.experts.C.oscillators.N1.Rr", "drives, R, C", ["cpg=C"]),
    "learner=actor_critic": ("learner.eta_actr", "name, seed_offset, input, eta_actor, eta_critic", []),
    "learner.noise": ("learner.noise.strat", "start, end, anneal_fraction", []),
    "learner=cma_es": ("learner.sigma", "name, seed_offset, input, x0, sigma0", ["learner=cma_es"]),
    "learner=random_search": ("learner.seed_ofset", "name, seed_offset, input", ["learner=random_search"]),
    "learner.input": ("learner.input.max_sise", "max_size", []),
}


@pytest.mark.parametrize("plus", ["", "+"], ids=["set", "added"])
@pytest.mark.parametrize("group", list(GROUPS))
def test_every_group_refuses_an_unknown_key_in_one_line(group, plus):
    key, allowed, extra = GROUPS[group]
    with pytest.raises(ConfigError) as err:
        check_command_keys([*extra, f"{plus}{key}=1"])
    message = str(err.value)
    assert message.startswith(f"{key}: no such key (allowed here: {allowed}") and "\n" not in message


def test_known_keys_and_sweeps_pass():
    check_command_keys(["learner.eta_actor=0.2", "cpg=C", "+cpg.experts.C.oscillators.N1.R=0.5",
                        "seed=0,1", "hydra/launcher=joblib", "object.friction=0.3,1.0"])


@pytest.mark.slow
@pytest.mark.parametrize("args", [["learner.eta_actr=0.5"], ["+object.hinge_frcition=0.01"]])
def test_the_app_stops_with_exit_2_before_making_a_folder(tmp_path, args):
    res = subprocess.run([sys.executable, str(ROOT / "run.py"), *args, "trials=1"], cwd=tmp_path,
                         capture_output=True, text=True, timeout=300)
    assert res.returncode == 2
    errors = [line for line in res.stderr.splitlines() if line.startswith("error: ")]
    assert len(errors) == 1 and "no such key (allowed here:" in errors[0], res.stderr
    assert "Traceback" not in res.stderr and not (tmp_path / "outputs").exists()


def test_learner_defaults_live_in_the_schema_alone():
    composed = compose_config().learner
    assert OmegaConf.to_container(composed) == OmegaConf.to_container(OmegaConf.structured(ActorCriticConfig))
    built = ActorCritic.from_config({"name": "actor_critic"}, 4, 10, 100, 0)
    plain = ActorCritic(4, 10, 100, 0)
    assert (built.eta_actor, built.noise_start, built.anneal_fraction) == \
        (plain.eta_actor, plain.noise_start, plain.anneal_fraction) == (0.1, 0.5, 0.6)
    assert typed_learner({"name": "actor_critic", "eta_actor": 0.3}).eta_actor == 0.3


def test_a_cpg_is_read_through_its_schema():
    cpg = OmegaConf.merge(OmegaConf.structured(CpgConfig), compose_config(["cpg=S"]).cpg)
    assert cpg.ranges.nu == [0.0, 6.0] and cpg.experts.S.oscillators.N1.R is None
    with pytest.raises(ConfigError, match=r"^learner\.init\.actor\.scal: no such key"):
        typed_learner({"name": "actor_critic", "init": {"actor": {"scal": 1}}})


# ---------------------------------------------------------------------- compose_config
@pytest.mark.parametrize("overrides", [
    ["seed=3", "trials=6", "checkpoint_every=3", "task.steps=30"],
    ["hand=dlr", "object=cube_large", "task.steps=30", "task.steps=40"],
    ["learner=cma_es", "learner.sigma0=0.3", "+learner.options.CMA_diagonal=true"],
    ["+experiment=across_objects", "object.hinge_friction=0.003", "curriculum.held_out=cube_medium"],
    ["hand.object_anchor=[0.0,1.0,0.0]", "rollout_trials=[5]", "object.mass=null", "physics=mujoco"],
    ["object.friction=${hand.friction}", "cpg=C", "cpg.ranges.nu=[1.0,2.0]", "cpg.initial_phase=locked"],
])
def test_compose_config_is_hydras_composition(overrides):
    """compose_config composes the files once and sets plain values after (cpg_lab/config/compose.py):
    the config is Hydra's own, with every override given to Hydra."""
    assert OmegaConf.to_yaml(compose_config(overrides)) == OmegaConf.to_yaml(compose_by_hydra(overrides))
    again = compose_config(overrides)
    again.seed = 99                                     # each call's config is its own
    assert compose_config(overrides).seed != 99 or "seed=99" in overrides


@pytest.mark.parametrize("overrides", [["trails=1"], ["task.steps=abc"], ["hand.thumb=1"], ["cpg=C", "cpg=1"]])
def test_compose_config_fails_as_hydra_does(overrides):
    with pytest.raises(Exception) as ours:
        compose_config(overrides)
    with pytest.raises(Exception) as hydras:
        compose_by_hydra(overrides)
    assert type(ours.value) is type(hydras.value) and str(ours.value) == str(hydras.value)
