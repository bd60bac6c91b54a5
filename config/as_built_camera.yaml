# The thesis camera (config/thesis_camera.yaml) as one might build it: the design plus an
# `as_built` block, the case issue 12 calibrates. The simulator renders this camera; the
# software under test is given only the design (or a calibration made from these images).
# Principal point 5 px off, focal length 1 % long, Mirror 2 tilted 0.5 deg (toward azimuth
# 60 deg) and shifted 1 mm across the axis, Mirror 1 2 mm up the axis.
version: 1
name: thesis camera as built (issue 12 acceptance case)
image: {width: 1600, height: 1200}
focal_length_px: 2187.5
principal_point: [799.5, 599.5]
mirror1: {a: 0.0958, b: 0.1154}
mirror2: {a: 0.0241, b: 0.0438}
# ARCAM-200SO (33 x 33 x 50 mm) with its C-mount lens, behind the lens centre.
camera_body: {radius: 0.025, length: 0.10}
# Chosen with `omniguide coverage` (docs/camera.md): the thesis raised the optical axis by 45
# deg, which leaves the ground ahead without stereo. Raising it to 78 deg with O1 at 0.55 m
# puts the lens 0.26 m above the ground (clear of the 0.22 m top plate, in front of the
# axle) and gives stereo from ~0.75 m beside and ~1.3 m ahead of the axle centre; the price
# is no view of the ground more than ~2.5 m behind (it is above the tilted focal planes).
mount:
  position: [0.08, 0.0, 0.55]   # O1 in the base frame (x forward, y left, z up), m
  tilt_deg: 78                  # optical axis (lens -> mirrors) above the horizontal
  yaw_deg: 0                    # 0: the lens is in front, the camera looks forward
  roll_deg: 0
as_built:
  principal_point_offset_px: [5, 0]   # px, added to principal_point
  focal_length_error: 0.01            # relative: the focal length is 1 % longer
  mirror1: {axial_offset: 0.002}      # m along the axis, toward the mirrors
  mirror2: {lateral_offset: [0, 0.001], tilt_deg: 0.5, tilt_azimuth_deg: 60}
