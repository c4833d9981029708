# @package _global_
# The unsimplified physics model: gravity on the hand and compensated by g(q) from inverse dynamics at every
# sub-step (Eq 13), held joints held by position motors, finger links as a cylinder + a sphere, every link
# tested against the object (Bullet's 50 solver iterations are the default's too). The default model takes three of the cheaper
# readings — no gravity, capsules, the contact filter (docs/physics.md, "the faster physics", and the study
# that chose them). The free-hinge reference runs (results/free_hinge) were made on this model,
# with a g(q) that left out the coupled followers' load.
#   python run.py +experiment=full_physics
experiment_name: full_physics  # its own folders: the same overrides on the default model never share one
controller:
  gravity_compensation: true
  gravity: [0.0, 0.0, -9.81]
hand:
  held_as: motor
  collision_shape: cylinder_sphere
  unreachable_links: []
