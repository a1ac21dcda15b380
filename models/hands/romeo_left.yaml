# Romeo's left hand (example-robot-data, BSD-3): one motor, LHand; every other finger joint
# follows it through the URDF's <mimic> tags (multiplier 1, the thumb's base -1). The home
# grasp: the four fingertip points at LHand = 0.5 rad lie on one sphere (their circumsphere,
# computed by forward kinematics and written to full precision), so the coupled fingers close
# on the ball exactly at that one value. docs/hands.md says how to recompute it.
description: Romeo's left hand (example-robot-data, BSD-3), one motor (LHand) and mimic couplings, four fingertips on an 83 mm ball
name: romeo_left
urdf:
  - file: package://example-robot-data/robots/romeo_description/urdf/romeo.urdf
    root: l_wrist
palm:
  link: l_wrist
  rpy: [3.141592653589793, 0.0, 0.0]
fingers:
  - name: finger1
    joints: [LHand, LFinger12, LFinger13]
    tip: LFinger13Link
    contact_offset: [0.015, 0.0, -0.004]
  - name: finger2
    joints: [LFinger21, LFinger22, LFinger23]
    tip: LFinger23Link
    contact_offset: [0.015, 0.0, -0.004]
  - name: finger3
    joints: [LFinger31, LFinger32, LFinger33]
    tip: LFinger33Link
    contact_offset: [0.015, 0.0, -0.004]
  - name: thumb
    joints: [LThumb1, LThumb2, LThumb3]
    tip: LThumb3Link
    contact_offset: [0.015, 0.0, -0.004]
object:
  shape: sphere
  size: [0.08302460727573181]
  mass: 0.1
  contacts:
    - [0.03470118154496288, -0.022382770930807188, -0.004255692442472363]
    - [0.04094658918751359, 0.005307827547866561, -0.004298273368862883]
    - [0.024691181480060054, 0.03309842885603817, -0.004255692388189722]
    - [-0.018301216050482363, 0.03428233738090251, 0.014596512874584695]
transmission: urdf
home_pose: [0.09161727675813747, -0.005307829145972234, 0.041568560183309816, 0, 0, 0]
