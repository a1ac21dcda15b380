# TriFinger (edu): three finger_edu fingers of example-robot-data, mounted as the TriFinger
# platform mounts them (120 degrees apart about a vertical axis, pointing down at a cube).
description: the TriFinger (three finger_edu fingers of example-robot-data, BSD-3) holding its 65 mm cube off the face centres, where each contact normal is its face's
name: trifinger_off_centre
urdf:
  - file: package://example-robot-data/robots/finger_edu_description/robots/finger_edu.urdf
    prefix: f0_
    xyz: [-0.0455, 0.0, 0.0]
    rpy: [0.0, 0.0, 0.0]
  - file: package://example-robot-data/robots/finger_edu_description/robots/finger_edu.urdf
    prefix: f120_
    xyz: [0.02275, 0.03940415587219196, 0.0]
    rpy: [0.0, 0.0, -2.0943951023931953]
  - file: package://example-robot-data/robots/finger_edu_description/robots/finger_edu.urdf
    prefix: f240_
    xyz: [0.02275, -0.03940415587219196, 0.0]
    rpy: [0.0, 0.0, -4.1887902047863905]
palm:
  link: mount
  xyz: [0.0, 0.0, 0.283]
  rpy: [3.141592653589793, 0.0, 0.0]
fingers:
  - name: finger0
    joints: [f0_finger_base_to_upper_joint, f0_finger_upper_to_middle_joint, f0_finger_middle_to_lower_joint]
    tip: f0_finger_tip_link
    ik_lower: [-1.5707963267948966, -1.5707963267948966, -3.141592653589793]
    ik_upper: [1.5707963267948966, 1.5707963267948966, 0.0]
  - name: finger120
    joints: [f120_finger_base_to_upper_joint, f120_finger_upper_to_middle_joint, f120_finger_middle_to_lower_joint]
    tip: f120_finger_tip_link
    ik_lower: [-1.5707963267948966, -1.5707963267948966, -3.141592653589793]
    ik_upper: [1.5707963267948966, 1.5707963267948966, 0.0]
  - name: finger240
    joints: [f240_finger_base_to_upper_joint, f240_finger_upper_to_middle_joint, f240_finger_middle_to_lower_joint]
    tip: f240_finger_tip_link
    ik_lower: [-1.5707963267948966, -1.5707963267948966, -3.141592653589793]
    ik_upper: [1.5707963267948966, 1.5707963267948966, 0.0]
object:
  shape: box
  size: [0.065, 0.065, 0.065]
  mass: 0.094
  # off the face centres: the normal at each is its face's, not the line to the centre
  contacts: [[-0.0325, 0.006, -0.005], [0.007, -0.0325, 0.004], [-0.005, 0.0325, -0.006]]
transmission: direct
torque_limit: 0.36
gravity: [0, 0, 9.81]
home_pose: [0, 0, 0.2505, 0, 0, 0]
