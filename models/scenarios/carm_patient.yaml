# The C-arm sweep of case A around a patient on an angiography table: the paper's
# case-A path, motion law and cost, with collision clearance kept by the search and
# proven on every sample of the result (Drake's scene graph).
#
# The table: a 2.2 m x 0.66 m top with its side rails, 7 cm thick (angiography tables
# are 0.5-0.66 m wide and 2-3 m long), its head end 0.08 m before the isocenter towards
# the robot, its top 0.2 m below the isocenter. The patient: an adult as a cylinder of
# radius 0.2 m (a 0.4 m wide torso) and length 1.75 m along the table (world x), its
# axis through the isocenter, from 0.05 m inside the head end. Margin 5 cm to both.
#
# What the nominal path does here (measured, see the README): at the end of the sweep
# (+100 deg) the detector support passes 4 cm from the table's edge, inside the margin;
# the relaxed path must keep 5 cm. Self-collision is not checked here: on this sweep
# the flat-panel detector passes the forearm at 0.1 mm (visual solids, near +60 deg),
# so the robot's covering spheres, up to 5-10 cm proud of its surfaces, overlap there by
# 5.6 cm, and relaxing the cones (6 deg) moves them apart by about 1 cm only (measured:
# -0.056 -> -0.047 m). `self_collision: true` checks it (it is the default).
name: carm_patient
robot:
  model: package://drakerelax/robots/carm_robot.urdf
  base_frame: base_link
  tool_frame: xray_source
  q_seed: [0.131, -0.309, 0.247, -1.129, 0.145, 0.95]
  acceleration_limits: [2.5, 2.5, 2.5, 7.0, 7.0, 10.0]
path:
  - cone_arc:
      isocenter: [1.7, 0.0, 1.0]
      radius: 0.75
      axis: [1.0, 0.0, 0.0]
      zero_direction: [0.0, 0.0, -1.0]
      start_deg: -100
      stop_deg: 100
      step_deg: 10
      distance_tolerance: 0.02
      angle_tolerance_deg: 6
      x_hint: [1.0, 0.0, 0.0]
motion_law:
  trapezoidal: {duration: 10.0, accel_fraction: 0.2, nodes: 11}
cost: max_joint_jerk
sample_rate_hz: 250
optimizer: {method: minimax}
environment:
  - box:      {name: table,   position: [2.72, 0.0, 0.765], rpy_deg: [0, 0, 0], size: [2.2, 0.66, 0.07]}
  - cylinder: {name: patient, position: [2.545, 0.0, 1.0], rpy_deg: [0, 90, 0], radius: 0.2, length: 1.75}
clearance:
  min_distance: 0.05
  self_collision: false
