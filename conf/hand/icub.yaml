# iCub hand (the paper, Sect. 2.6; docs/physics.md): a 2-year-old's size, thumb opposition an active DOF.
name: icub
urdf: urdf/icub_hand.urdf
scale: 1.0
dofs:
  FE_I: {name: FE_I, joint: index_pip, range_deg: [0, 90], kp: 500, kd: 10}
  AA_I: {name: AA_I, joint: index_aa, range_deg: [-15, 15], kp: 500, kd: 10}
  FE_T: {name: FE_T, joint: thumb_mcp, range_deg: [0, 90], kp: 300, kd: 10}
thumb:
  opposition: active
  fixed_opposition_deg: 0.0
  rotation_dofs:
    active: {name: O_T, joint: thumb_opposition, range_deg: [0, 130], kp: 300, kd: 10}
    fixed: {name: AA_T, joint: thumb_aa, range_deg: [-15, 15], kp: 300, kd: 10}
couplings:  # distal joints follow their driver 1:1 (the paper: "coupled"; the real hand takes half)
  - {joint: index_dip, master: index_pip, ratio: 1.0}
  - {joint: thumb_pip, master: thumb_mcp, ratio: 1.0}
  - {joint: thumb_dip, master: thumb_mcp, ratio: 1.0}
finger_links:
  index: [index_proximal, index_medial, index_distal]
  thumb: [thumb_metacarpal, thumb_proximal, thumb_medial, thumb_distal]
tips: {index: index_tip, thumb: thumb_tip}
friction: 1.0
object_anchor: [-0.005, 0.065, 0.010]  # hand frame (m), scaled with the hand
object_offset: [0.0, 0.0, 1.0]  # × the object radius: its bottom clears the straight fingers
# The model PyBullet loads (docs/physics.md, "the faster physics"; +experiment=full_physics undoes these).
# hand.held_as stays the schema's motor: frozen held joints changed the iCub's impacts (the study).
collision_shape: capsule  # each finger link's cylinder + end sphere as one capsule, at the finger's radius
unreachable_links: [palm, middle_proximal, middle_medial, middle_distal]  # below the object, which only turns about z
