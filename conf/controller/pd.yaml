# Eq 13 as explicit joint torque, recomputed at every physics sub-step (physics.pybullet.substeps per control step).
# How the paper's gains are read (docs/physics.md): as N·mm/rad (gain_scale 1e-3), with a
# reflected motor inertia of armature_factor × each moving link's inertia.
control_dt: 0.01
gain_scale: 1.0e-3
armature_factor: 100.0
# A fixed hand under exact gravity compensation moves as one without gravity, and the object turns about
# the vertical: gravity is off and g(q) = 0 (docs/physics.md); +experiment=full_physics loads it and compensates.
gravity_compensation: false
gravity: [0.0, 0.0, 0.0]
max_joint_velocity: 90.0        # rad/s: above it (Bullet clamps at 100) the physics is called diverged
max_range_excursion_deg: 10.0   # a DOF this far past its range: diverged too
