# zmpbench footstep plan: metres, seconds, angles in degrees (docs/plans.md)
#
# A walk turning left by 45 degrees: 8 steps along an arc of radius 0.8 m (the centreline of the
# feet), each turning the heading by 5.625 deg (0.0785 m along the arc), then one step closing the
# feet side by side, facing 45 deg. Feet 0.078 m apart (the HOAP-2 walk's step width); positions
# rounded to 0.1 mm. Load it with zmpbench.plan_file.load_plan("docs/examples/turn_left_45.yaml").
version: 1
step_duration: 0.8   # DSP + SSP of every swing [s]
dsp_duration: 0.2    # double support before each swing and the final one [s]
initial_rest: 1.0
final_rest: 1.0
foot_shape: {length: 0.098, width: 0.063}   # the HOAP-2 sole
footsteps:
  # the initial stance, facing +x
  - {foot: right, position: [0.0000, -0.0390, 0.0], yaw_deg: 0.0}
  - {foot: left,  position: [0.0000,  0.0390, 0.0], yaw_deg: 0.0}
  # 8 steps turning 5.625 deg each
  - {foot: right, position: [0.0822, -0.0350, 0.0], yaw_deg: 5.625}
  - {foot: left,  position: [0.1485,  0.0536, 0.0], yaw_deg: 11.25}
  - {foot: right, position: [0.2435, -0.0029, 0.0], yaw_deg: 16.875}
  - {foot: left,  position: [0.2912,  0.0969, 0.0], yaw_deg: 22.5}
  - {foot: right, position: [0.3955,  0.0601, 0.0], yaw_deg: 28.125}
  - {foot: left,  position: [0.4228,  0.1673, 0.0], yaw_deg: 33.75}
  - {foot: right, position: [0.5323,  0.1514, 0.0], yaw_deg: 39.375}
  - {foot: left,  position: [0.5381,  0.2619, 0.0], yaw_deg: 45.0}
  # the closing step: the right foot beside the left, both facing 45 deg
  - {foot: right, position: [0.5933,  0.2067, 0.0], yaw_deg: 45.0}
