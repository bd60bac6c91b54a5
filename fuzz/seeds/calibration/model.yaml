# omniguide calibrate-camera --method model (26 landmarks; camera config/thesis_camera.yaml)
version: 1
method: model
image: {width: 1600, height: 1200}  # px
design: {mirror1: {a: 0.0958, b: 0.1154}, mirror2: {a: 0.0241, b: 0.0438}}  # m
model:  # the camera as built: lens and each mirror's pose (m, deg, px)
  focal_length_px: 2157.26972237
  principal_point: [799.654673407, 599.528509076]
  mirror1: {lateral_offset: [0, 0], axial_offset: -0.00373066166197, tilt_deg: 0, tilt_azimuth_deg: 0}
  mirror2: {lateral_offset: [0, 0], axial_offset: -0.00136412242251, tilt_deg: 0, tilt_azimuth_deg: 0}
  # 1-sigma of f, cx, cy (px), then per mirror lateral x, y, axial (m), tilt x, y (rad)
  sigma: [13.5869099662, 3.96610587723, 4.92128275984, 0.000648564049019, 0.000790529084009, 0.00160891078577, 0.00219284514993, 0.000604706137552, 0.000197399851177, 0.000243193993554, 0.000657310331245, 0.00357386875394, 0.00100082353674]
