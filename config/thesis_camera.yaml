# The thesis two-mirror omni-camera (Table 3.1 read as ERRATA 4: Mirror 1's a and b are
# transposed in print) on a 1600x1200 sensor with 4.0 um pixels. f = 8.75 mm (inside the
# thesis's 6-15 mm zoom lens, Table 2.3) images Mirror 1's rim at r1 = 580 px and Mirror 2's
# at r2 = 290 px, the thesis's 2:1 ratio. Made with:
#   omniguide design --focal 0.00875 --rim-image-radius 0.00232 --camera-out ...
# (rounded to the table's 0.1 mm). Units: px for the image, m for lengths, degrees where a
# key says _deg.
version: 1
name: thesis camera, raised mount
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
