# TriFinger (edu): three finger_edu fingers of example-robot-data, mounted as the TriFinger
# platform mounts them (120 degrees apart about a vertical axis, pointing down at a cube).
description: the TriFinger (three finger_edu fingers of example-robot-data, BSD-3) holding a capsule read from a mesh (models/examples/meshes/capsule.stl, made by scripts/make_example_meshes.py)
name: trifinger_capsule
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
  # a 65 mm capsule, 115 mm long, its axis along the object's z; the object frame's origin is
  # its mass centre (the file's origin is 30 mm lower: the loader moves the mesh)
  mesh: meshes/capsule.stl
  density: 300                # [kg/m^3]: the mass is density x the mesh's volume
  # on the round capsule's side, above and below mid-height; each is projected onto the flat
  # side of the 32-sided mesh there (0.16 mm in), whose normal is level: not to the centre
  contacts: [[-0.0325, 0, 0.012], [0, -0.0325, -0.01], [0, 0.0325, 0.008]]
  contact_tolerance: 0.0005   # [m]; default 1e-3 of the mesh's largest extent (0.115 mm)
transmission: direct
torque_limit: 0.36
gravity: [0, 0, 9.81]
home_pose: [0, 0, 0.2505, 0, 0, 0]
