# The right hand of the Unitree G1 humanoid (example-robot-data, BSD-3), cut from the whole
# robot at its palm link: a three-joint thumb and two two-joint fingers holding a ball.
description: the right hand of the Unitree G1 (example-robot-data, BSD-3), three fingertips on an 87 mm ball
name: g1
urdf:
  - file: package://example-robot-data/robots/g1_description/urdf/g1_29dof_with_hand_rev_1_0.urdf
    root: right_hand_palm_link
palm:
  link: right_hand_palm_link
  xyz: [0.0435, 0.0, 0.0]
  rpy: [-1.5707963267948966, 0.0, 0.0]
fingers:
  - name: thumb
    joints: [right_hand_thumb_0_joint, right_hand_thumb_1_joint, right_hand_thumb_2_joint]
    tip: right_hand_thumb_2_link
    contact_offset: [0.008, 0.042, 0.0]
  - name: index
    joints: [right_hand_index_0_joint, right_hand_index_1_joint]
    tip: right_hand_index_1_link
    contact_offset: [0.042, 0.008, 0.0]
  - name: middle
    joints: [right_hand_middle_0_joint, right_hand_middle_1_joint]
    tip: right_hand_middle_1_link
    contact_offset: [0.042, 0.008, 0.0]
object:
  shape: sphere
  size: [0.0871147]
  mass: 0.1
  contacts:
    - [-0.03992703929264244, 0.0, 0.017409017905985258]
    - [0.03019388814574822, -0.028499999999999984, -0.013165161972766404]
    - [0.03019388814574822, 0.02850000000000002, -0.013165161972766432]
transmission: direct
home_pose: [0.04797991540162724, 0.0, 0.0816104701170707, 0, 0, 0]
