# The default run: iCub, small sphere, CPG-H, the paper's actor-critic, 5000 trials (the paper's Section 4).
# Every group mirrors a component of cpg_lab/; experiments (+experiment=NAME) override groups.
defaults:
  - run_schema
  - hand: icub
  - object: sphere_small
  - cpg: H
  - learner: actor_critic
  - controller: pd
  - physics: pybullet  # the engine: pybullet | mujoco (conf/physics/)
  - paths: default
  - logger: none  # none | tensorboard | mlflow, or several: logger=[tensorboard,mlflow] (docs/app.md)
  - hydra: default
  - _self_
  - optional local: default  # conf/local/default.yaml, git-ignored: machine-specific overrides
# +experiment=NAME appends conf/experiment/NAME.yaml after these, so it overrides them.

experiment_name: default
seed: 0
trials: 5000
checkpoint_every: 250
rollout_trials: [0, -1]
# The paper's task, on either engine (docs/calibration.md says how each value was chosen, before the
# runs that use it): the object's hinge resists with a Coulomb friction, the reward is counted in a unit.
# Set here, after the object group, so that +experiment=NAME and the command line win.
object:
  hinge_friction: 0.01
task:
  reward_unit: turn
