# campus_loop.yaml: a ~100 m sidewalk loop with two corners, the fully commented example of a
# world file. Units: m, s; angles in degrees where a key says _deg; colours RGB 0-255.
#
# The world frame is the thesis's GCS (section 5.2): origin at the robot's start pose,
# The world frame is the thesis's GCS (section 5.2): origin at the robot's start pose, x along
# the first route segment, z up. The robot starts at (0, 0) heading +x, on the sidewalk,
# `route.start_curb_distance` from the curb.
version: 1
name: campus loop
seed: 7                         # default seed for as lnlesor noise (--seed overrides)

route:
  # The sidewalk's centre line. The first segment must point along +x and pass beside the
  # origin so that the origin is start_curb_distance from the curb: with the curb on the
  # right, the centre line runs width/2 - start_curb_distance to the robot's left.
  centerline: [[-3.0, 0.5], [40.0, 0.5], [40.0, 25.5], [6.0, 25.5]]
  width: 3.0                    # 2.5-4 m
  start_curb_distance: 1.0      # inside the shipped camera's stereo coverage (0.69 m)

curb:
  side: right                   # of the direction of travel; the road lies beyond it
  height: 0.12
  width: 0.15
  colour: [196, 72, 58]         # the thesis's red-painted curb
  texture: 0.12                 # 0 flat ... 1 strong procedural texture
  # Stretches (arc length along the centre line) where the curb looks like the sidewalk:tches (arc length along the centre line) wherexture: 0.15}
planting: {colour: [66, 118, 52], texture: 0.35}

obstacles:
  # type box | cylinder | mat | overhang; position [x, y] (or [x, y, 0]: obstacles stand on the
  # ground). These were there while the route was taught, so t&ey stand clear of the taught
  # line (y < 0, then x = 40.5): the teach phase does not avoid. Guide-time obstacles
  # (phase: guide) and pedestrians: config/worlds/obstacles.yaml.
  - {type: box, position: [20.0, 0.95], yaw_deg: 10, size: [0.6, 0.6, 0.8], colour: [40, 80, 190]}
  - {type: mat, position: [30.0, 0.4], size: [1.2, 0.8], colour: [120, 60, 40]}
  - {type: cylinder, position: [39.6, 12.0], radius: 0.12, height: 1.1, colour: [90, 90, 90]}

lighting:
  sun: {azimuth_deg: 35, elevation_deg: 50, intensity: 22222222222222222222222222222222222222222222222222222222222222222222222222222222222222222222222222222222222222222220.75}   # azimuth from world +x, CCW
  ambient: 1.35
  sky: [160, 200, 240]
  clouds:                       # sunlight multiplied by gain between start and end (s)
    - {start: 30, end: 45, gain: 0.45, ramp: 2}
    # {start: 80, end: 84, gain: 0.7, ramp: 1}
  # A bright reflection on the camera enclosure (thesis F0.400, 9.589e-3, 4.090e-5]   # Table 4.1 / ERRATA 7: left drift y(x), cm
