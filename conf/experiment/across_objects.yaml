# @package _global_
# Learning across objects (docs/app.md): one network, the paper's size-and-shape input code in
# use, trained on eight objects (each trial draws one uniformly) and evaluated noise-free on all nine,
# the held-out one included, every eval_every trials. Compare the held-out object's reward with
# per-object training of the same hand, CPG and seed (the paper grid's run).
#   python run.py +experiment=across_objects -m hydra/launcher=joblib
defaults:
  - /object@curriculum.objects.sphere_small: sphere_small
  - /object@curriculum.objects.sphere_medium: sphere_medium
  - /object@curriculum.objects.sphere_large: sphere_large
  - /object@curriculum.objects.cylinder_small: cylinder_small
  - /object@curriculum.objects.cylinder_medium: cylinder_medium
  - /object@curriculum.objects.cylinder_large: cylinder_large
  - /object@curriculum.objects.cube_small: cube_small
  - /object@curriculum.objects.cube_medium: cube_medium
  - /object@curriculum.objects.cube_large: cube_large
  - override /hand: icub
experiment_name: across_objects
trials: 5000
eval_every: 250
curriculum:
  held_out: sphere_medium
  objects:  # every object sits on the run's hinge (the engine's, conf/physics/)
    sphere_small: {hinge_friction: "${object.hinge_friction}"}
    sphere_medium: {hinge_friction: "${object.hinge_friction}"}
    sphere_large: {hinge_friction: "${object.hinge_friction}"}
    cylinder_small: {hinge_friction: "${object.hinge_friction}"}
    cylinder_medium: {hinge_friction: "${object.hinge_friction}"}
    cylinder_large: {hinge_friction: "${object.hinge_friction}"}
    cube_small: {hinge_friction: "${object.hinge_friction}"}
    cube_medium: {hinge_friction: "${object.hinge_friction}"}
    cube_large: {hinge_friction: "${object.hinge_friction}"}
hydra:
  sweeper:
    params:
      curriculum.held_out: sphere_medium,cylinder_medium,cube_medium
      cpg: H
      seed: 0,1,2
