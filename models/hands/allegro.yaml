# The right Allegro hand of example-robot-data holding a 70 mm ball with four fingertips.
description: the right Allegro hand (example-robot-data, BSD-3), four fingertips on a 70 mm ball
name: allegro
urdf: package://example-robot-data/robots/allegro_hand_description/urdf/allegro_right_hand.urdf
palm:
  link: palm_link
  xyz: [0.0111, 0.0, 0.0]
  rpy: [3.141592653589793, -1.5707963267948966, 0.0]
fingers:
  - name: index
    joints: [joint_0.0, joint_1.0, joint_2.0, joint_3.0]
    tip: link_3.0_tip
    radius: 0.012
  - name: middle
    joints: [joint_4.0, joint_5.0, joint_6.0, joint_7.0]
    tip: link_7.0_tip
    radius: 0.012
  - name: ring
    joints: [joint_8.0, joint_9.0, joint_10.0, joint_11.0]
    tip: link_11.0_tip
    radius: 0.012
  - name: thumb
    joints: [joint_12.0, joint_13.0, joint_14.0, joint_15.0]
    tip: link_15.0_tip
    radius: 0.012
object:
  shape: sphere
  size: [0.07]
  mass: 0.1
  contacts:
    - [0.023225, -0.025928, -0.003654]
    - [0.033966, 0.004169, -0.007343]
    - [0.01949, 0.028928, -0.002884]
    - [-0.032773, -0.011134, 0.005192]
transmission: direct
home_pose: [0.0308, -0.0057, 0.0864, 0, 0, 0]
