checkpoint_every: 250
controller:
  armature_factor: 100.0
  control_dt: 0.01
  gain_scale: 0.001
  gravity:
  - 0.0
  - 0.0
  - 0.0
  gravity_compensation: false
  max_joint_velocity: 90.0
  max_range_excursion_deg: 10.0
cpg:
  constants:
    a: 20.0
    b: 20.0
    w: 1.0
  experts:
    C:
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
    M:
      couplings:
      - between:
        - N1
        - N2
      oscillators:
        N1:
          drives:
          - FE_I
          - FE_T
        N2:
          drives:
          - AA_I
          - ROT_T
    S:
      couplings: []
      oscillators:
        N1:
          drives:
          - FE_I
          - AA_I
          - FE_T
          - ROT_T
  initial_phase: zero
  name: H
  ranges:
    C:
    - 0.0
    - 2.0
    R:
    - 0.0
    - 1.0
    nu:
    - 0.0
    - 6.0
    phi:
    - -3.0
    - 3.0
  selector: true
  shared_frequency: C
eval_every: 0
experiment_name: paper_icub
final_fraction: 0.05
hand:
  collision_shape: capsule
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
  dofs:
    AA_I:
      joint: index_aa
      kd: 10.0
      kp: 500.0
      name: AA_I
      range_deg:
      - -15.0
      - 15.0
    FE_I:
      joint: index_pip
      kd: 10.0
      kp: 500.0
      name: FE_I
      range_deg:
      - 0.0
      - 90.0
    FE_T:
      joint: thumb_mcp
      kd: 10.0
      kp: 300.0
      name: FE_T
      range_deg:
      - 0.0
      - 90.0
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
  friction: 1.0
  held_as: motor
  name: icub
  object_anchor:
  - -0.005
  - 0.065
  - 0.01
  object_offset:
  - 0.0
  - 0.0
  - 1.0
  scale: 1.0
  scale_mass: true
  start_deg: {}
  thumb:
    fixed_opposition_deg: 0.0
    opposition: active
    rotation_dofs:
      active:
        joint: thumb_opposition
        kd: 10.0
        kp: 300.0
        name: O_T
        range_deg:
        - 0.0
        - 130.0
      fixed:
        joint: thumb_aa
        kd: 10.0
        kp: 300.0
        name: AA_T
        range_deg:
        - -15.0
        - 15.0
  tips:
    index: index_tip
    thumb: thumb_tip
  unreachable_links:
  - palm
  - middle_proximal
  - middle_medial
  - middle_distal
  urdf: urdf/icub_hand.urdf
learner:
  bias: false
  eta_actor: 0.1
  eta_critic: 0.1
  init:
    actor:
      distribution: uniform
      scale: 0.1
    critic:
      distribution: zeros
      scale: 0.0
  input:
    max_size: 0.036
  name: actor_critic
  noise:
    anneal_fraction: 0.6
    end: 0.05
    start: 0.5
  seed_offset: 0
object:
  density: 500.0
  friction: 1.0
  hinge_damping: 0.0
  hinge_friction: 0.01
  name: cube_medium
  shape: cube
  size: 0.032
physics:
  engine: pybullet
  pybullet:
    solver_iterations: 50
    substeps:
      icub: 4
rollout_trials:
- 0
- -1
seed: 1
task:
  direction: 0
  reward_scale: 1.0
  reward_unit: turn
  steps: 300
trials: 5000
