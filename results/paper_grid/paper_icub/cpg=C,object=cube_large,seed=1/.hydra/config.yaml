hand:
  name: icub
  urdf: urdf/icub_hand.urdf
  scale: 1.0
  scale_mass: true
  dofs:
    FE_I:
      name: FE_I
      joint: index_pip
      range_deg:
      - 0.0
      - 90.0
      kp: 500.0
      kd: 10.0
    AA_I:
      name: AA_I
      joint: index_aa
      range_deg:
      - -15.0
      - 15.0
      kp: 500.0
      kd: 10.0
    FE_T:
      name: FE_T
      joint: thumb_mcp
      range_deg:
      - 0.0
      - 90.0
      kp: 300.0
      kd: 10.0
  thumb:
    opposition: active
    fixed_opposition_deg: 0.0
    rotation_dofs:
      active:
        name: O_T
        joint: thumb_opposition
        range_deg:
        - 0.0
        - 130.0
        kp: 300.0
        kd: 10.0
      fixed:
        name: AA_T
        joint: thumb_aa
        range_deg:
        - -15.0
        - 15.0
        kp: 300.0
        kd: 10.0
  couplings:
  - joint: index_dip
    master: index_pip
    ratio: 1.0
  - joint: thumb_pip
    master: thumb_mcp
    ratio: 1.0
  - joint: thumb_dip
    master: thumb_mcp
    ratio: 1.0
  start_deg: {}
  finger_links:
    index:
    - index_proximal
    - index_medial
    - index_distal
    thumb:
    - thumb_metacarpal
    - thumb_proximal
    - thumb_medial
    - thumb_distal
  tips:
    index: index_tip
    thumb: thumb_tip
  friction: 1.0
  object_anchor:
  - -0.005
  - 0.065
  - 0.01
  object_offset:
  - 0.0
  - 0.0
  - 1.0
  held_as: motor
  collision_shape: capsule
  unreachable_links:
  - palm
  - middle_proximal
  - middle_medial
  - middle_distal
object:
  name: cube_large
  shape: cube
  size: 0.036
  height: null
  mass: null
  density: 500.0
  friction: 1.0
  hinge_friction: 0.01
  hinge_damping: 0.0
controller:
  control_dt: 0.01
  gain_scale: 0.001
  armature_factor: 100.0
  gravity_compensation: false
  gravity:
  - 0.0
  - 0.0
  - 0.0
  max_joint_velocity: 90.0
  max_range_excursion_deg: 10.0
task:
  direction: 0
  reward_unit: turn
  reward_scale: 1.0
  steps: 300
curriculum:
  objects: {}
  held_out: null
physics:
  engine: pybullet
  pybullet:
    substeps:
      icub: 4
      dlr: 2
    solver_iterations: 50
  mujoco: null
cpg:
  name: C
  selector: false
  shared_frequency: null
  initial_phase: zero
  constants:
    a: 20.0
    b: 20.0
    w: 1.0
  ranges:
    nu:
    - 0.0
    - 6.0
    R:
    - 0.0
    - 1.0
    C:
    - 0.0
    - 2.0
    phi:
    - -3.0
    - 3.0
  experts:
    C:
      oscillators:
        N1:
          drives:
          - FE_I
        N2:
          drives:
          - AA_I
        N3:
          drives:
          - FE_T
        N4:
          drives:
          - ROT_T
      couplings:
      - between:
        - N1
        - N2
      - between:
        - N1
        - N3
      - between:
        - N3
        - N4
learner:
  name: actor_critic
  seed_offset: 0
  input:
    max_size: 0.036
  eta_actor: 0.1
  eta_critic: 0.1
  bias: false
  noise:
    start: 0.5
    end: 0.05
    anneal_fraction: 0.6
  init:
    actor:
      distribution: uniform
      scale: 0.1
    critic:
      distribution: zeros
      scale: 0.0
paths:
  root_dir: ${cwd:}
  output_dir: outputs
logger:
  tensorboard: null
  mlflow: null
experiment_name: paper_icub
seed: 1
trials: 5000
checkpoint_every: 250
rollout_trials:
- 0
- -1
eval_every: 0
final_fraction: 0.05
overwrite: false
progress: auto
log_every: 100
