# DLR/HIT hand II (the paper, Sect. 2.6; docs/physics.md): slightly bigger than an adult's, thumb opposition fixed.
name: dlr
urdf: urdf/dlr_hit_hand2.urdf
scale: 1.0
dofs:  # the paper's gains per finger are [AA, MCP, PIP]: AA and PIP are the controlled ones
  FE_I: {name: FE_I, joint: index_pip, range_deg: [0, 90], kp: 300, kd: 20}
  AA_I: {name: AA_I, joint: index_aa, range_deg: [-15, 15], kp: 450, kd: 27}
  FE_T: {name: FE_T, joint: thumb_pip, range_deg: [0, 90], kp: 150, kd: 20}
thumb:
  opposition: fixed
  fixed_opposition_deg: 44.0  # "44° inclination to z" (the 35° in the palm plane is the URDF's thumb base)
  rotation_dofs:
    active: {name: O_T, joint: thumb_opposition, range_deg: [0, 130], kp: 600, kd: 27}
    fixed: {name: AA_T, joint: thumb_aa, range_deg: [-15, 15], kp: 600, kd: 27}
couplings:  # index DIP = PIP 1:1 (steel coupling); the thumb's DIP is not coupled (held straight)
  - {joint: index_dip, master: index_pip, ratio: 1.0}
finger_links:
  index: [index_proximal, index_medial, index_distal]
  thumb: [thumb_metacarpal, thumb_proximal, thumb_medial, thumb_distal]
tips: {index: index_tip, thumb: thumb_tip}
friction: 1.0
object_anchor: [-0.02, 0.11, 0.022]  # hand frame (m), scaled with the hand
object_offset: [0.0, 0.0, 1.0]  # × the object radius: its bottom clears the straight fingers
# The model PyBullet loads (docs/physics.md, "the faster physics"; +experiment=full_physics undoes these).
# hand.held_as stays the schema's motor: frozen held joints changed the iCub's impacts (the study).
collision_shape: capsule  # each finger link's cylinder + end sphere as one capsule, at the finger's radius
unreachable_links: [palm, middle_proximal, middle_medial, middle_distal]  # below the object, which only turns about z
