# The default run: iCub, small sphere, CPG-H, the paper's actor-critic, 5000 trials (the paper's Section 4).
# Every group mirrors a component of cpg_lab/; experiments (+experiment=NAME) override groups.
defaults:
  - run_schema
  - hand: icub
  - object: sphere_small
  - cpg: H
  - learner: actor_critic
  - controller: pd
  - physics: pybullet  # after hand, object and controller: it sets the calibrated hinge (and mujoco.yaml hand and controller keys)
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
# The paper's task (docs/calibration.md): the hinge's friction and the reward's unit are the engine's,
# chosen by the calibration's rule on each engine, so the physics group sets them (conf/physics/*.yaml).
