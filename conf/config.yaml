# The default run: iCub, small sphere, CPG-H, the paper's actor-critic, 5000 trials (the paper's Section 4).
# Every group mirrors a component of cpg_lab/; experiments (+experiment=NAME) override groups.
defaults:
  - run_schema
  - hand: icub
  - object: sphere_small
  - cpg: H
  - learner: actor_critic
  - controller: pd
  - physics: pybullet  # after hand and controller: conf/physics/mujoco.yaml sets their PyBullet-only keys
  - paths: default
  - hydra: default
  - _self_
  - optional local: default  # conf/local/default.yaml, git-ignored: machine-specific overrides
# +experiment=NAME appends conf/experiment/NAME.yaml after these, so it overrides them.

experiment_name: default
seed: 0
trials: 5000
checkpoint_every: 250
rollout_trials: [0, -1]
# The paper's task (docs/calibration.md): the hinge resists with Coulomb friction, chosen by the calibration's
# rule; the reward stays the rotation in radians (task.reward_unit), which the same protocol chose. Without
# this key (the schema's 0) the hinge is free, as in +experiment=free_hinge and the free-hinge reference runs.
object:
  hinge_friction: 0.01
