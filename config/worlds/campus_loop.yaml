# campus_loop.yaml: a ~100 m sidewalk loop with two corners, the fully commented example of a
# world file. Units: m, s; angles in degrees where a key says _deg; colours RGB 0-255.
#
# The world frame is the thesis's GCS (section 5.2): origin at the robot's start pose, x along
# the first route segment, z up. The robot starts at (0, 0) heading +x, on the sidewalk,
# `route.start_curb_distance` from the curb.
version: 1
name: campus loop
seed: 7                         # default seed for all sensor noise (--seed overrides)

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
  # Stretches (arc length along the centre line) where the curb looks like the sidewalk:
  # the teach phase must be hand-guided there.
  disguised: [[52.0, 60.0]]

sidewalk: {colour: [168, 165, 158], texture: 0.08, tile: 0.9}   # tile: paving joints (m)
road: {colour: [74, 74, 78], texture: 0.15}
planting: {colour: [66, 118, 52], texture: 0.35}

obstacles:
  # type box | cylinder | mat | overhang; position [x, y] (or [x, y, 0]: obstacles stand on the
  # ground). These were there while the route was taught, so they stand clear of the taught
  # line (y = 0, then x = 40.5): the teach phase does not avoid. Guide-time obstacles
  # (phase: guide) and pedestrians: config/worlds/obstacles.yaml.
  - {type: box, position: [20.0, 0.95], yaw_deg: 10, size: [0.6, 0.6, 0.8], colour: [40, 80, 190]}
  - {type: mat, position: [30.0, 0.4], size: [1.2, 0.8], colour: [120, 60, 40]}
  - {type: cylinder, position: [39.6, 12.0], radius: 0.12, height: 1.1, colour: [90, 90, 90]}

lighting:
  sun: {azimuth_deg: 35, elevation_deg: 50, intensity: 0.75}   # azimuth from world +x, CCW
  ambient: 0.35
  sky: [160, 200, 240]
  clouds:                       # sunlight multiplied by gain between start and end (s)
    - {start: 30, end: 45, gain: 0.45, ramp: 2}
    - {start: 80, end: 84, gain: 0.7, ramp: 1}
  # A bright reflection on the camera enclosure (thesis Fig. 7.8), seen by Mirror 1.
  glare: {azimuth_deg: 120, elevation_deg: -12, radius_deg: 4, intensity: 0.8, start: 60, end: 70}

follower:
  start_gap: 1.2                # m behind the start along the route
  speed: [[0, 0.0], [2, 0.9], [40, 1.1], [90, 0.8]]   # (t s, v m/s), piecewise linear
  pauses: [[25, 28]]            # standing still between these times (s)
  step_length: 0.65
  leg_separation: 0.15
  shank_diameter: 0.11
  colour: [60, 55, 50]

# The guide phase's person (omniguide guide / demo): walks behind the robot on its own track
# and reacts to it, unlike the teach phase's scripted follower above. Body and gait are the
# follower's. Events run in order, each at_walked (m the person has walked) or at_time (s).
guided_person:
  speed: 0.9                    # preferred walking speed (m/s), 0.6-1.3
  start_gap: 0.6                # m from the robot's rear edge to the body centre at the start
  comfort_gap: 0.35             # m: never closer than this
  acceleration: 0.8             # m/s^2, a walker's
  deceleration: 1.5
  side_speed: 0.6               # m/s stepping aside and back
  events:
    - {at_walked: 15, type: pause, duration: 4}          # stands still (ties a shoelace)
    - {at_walked: 28, type: slow, duration: 15, speed: 0.6}   # a slow stretch
    - {at_walked: 70, type: step_aside, duration: 6, offset: 1.2}   # lets go, steps aside
    - {at_walked: 82, type: pause, duration: 3}

hands:                          # the teacher's hand poses on the camera enclosure (thesis 5.4)
  # at_distance: m driven; after: s after the previous pose ended; duration: s held;
  # retry_after (left_right only, default 2): s after it ended with the robot still driving
  # before the teacher touches again (0: never).
  # Before the disguised stretch (arc 52-60 m): UP stops and ends curb following (C = 1),
  # UP again confirms the stop (C = 2), UP a third time goes forward blind (C = 3); DOWN
  # past the stretch resumes curb following. LEFT + RIGHT at the end finishes the lesson.
  - {at_distance: 48.5, region: up, duration: 1.0}
  - {after: 1.0, region: up, duration: 1.0}
  - {after: 1.0, region: up, duration: 1.0}
  - {at_distance: 59.0, region: down, duration: 1.0}
  - {at_distance: 94.0, region: left_right, duration: 1.0}

noise:
  image_sigma: 2.0              # 8-bit levels
  sonar_sigma: 0.01             # m, plus sonar_relative_sigma x range
  sonar_relative_sigma: 0.01
  sonar_dropout: 0.02
  odometry_distance: 0.0075     # 1-sigma after 1 m driven (m); reference: ~0.75 %
  odometry_heading: 0.0075      # 1-sigma after 1 rad turned (rad)

drift_cm: [-0.400, 9.589e-3, 4.090e-5]   # Table 4.1 / ERRATA 7: left drift y(x), cm
