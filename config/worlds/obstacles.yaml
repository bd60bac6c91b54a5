# obstacles.yaml: issue 11's scenarios along one route, the commented example of guide-time
# obstacles and pedestrians (see campus_loop.yaml for every other key; docs/obstacles.md for
# what the robot does with each). Units: m, s; colours RGB 0-255.
#
# The route: 78 m straight with the curb on the right, a left turn, 18 m more. The robot is
# taught 1.0 m from the curb (y = 0); the sidewalk runs from the curb at y = -1.0 to its other
# edge at y = +2.0. Everything below has `phase: guide`: it was not there while the route was
# taught, and appears only in the guide phase.
#
# Keys every obstacle and pedestrian may have:
#   phase: guide | always        (default always)
#   from_time: s                 appears at this time of the run, or
#   from_distance: m             appears when the robot has driven this far
#   duration: s                  and goes again this long after it appeared
version: 1
name: obstacles
seed: 11

route:
  centerline: [[-2.0, 0.5], [78.0, 0.5], [78.0, 20.0]]
  width: 3.0
  start_curb_distance: 1.0

curb: {side: right, height: 0.12, width: 0.15, colour: [196, 72, 58], texture: 0.12}
sidewalk: {colour: [168, 165, 158], texture: 0.08, tile: 0.9}

obstacles:
  # type box | cylinder | mat | overhang; position [x, y] of the centre on the ground.
  # A mat (flat, <= 3 cm): driven over, no avoidance.
  - {type: mat, position: [7.0, 0.0], size: [1.2, 0.8], colour: [120, 60, 40], phase: guide}
  # A box in mid-sidewalk, across the robot's line: passed on either side (the shorter).
  - {type: box, position: [14.0, 0.15], size: [0.5, 0.5, 0.8], colour: [40, 80, 190],
     phase: guide}
  # A box near the curb: the curb side is too narrow, so it is passed on the far side.
  - {type: box, position: [22.0, -0.45], yaw_deg: 8, size: [0.5, 0.5, 0.6],
     colour: [200, 160, 40], phase: guide}
  # A long box reaching 0.2 m short of the sidewalk's other edge: passed curb-side, on the
  # sidewalk.
  - {type: box, position: [30.0, 0.9], size: [0.6, 1.8, 0.5], colour: [60, 140, 70],
     phase: guide}
  # A bin (cylinder) where the taught map has a node.
  - {type: cylinder, position: [38.0, 0.0], radius: 0.25, height: 0.9, colour: [90, 90, 90],
     phase: guide}
  # The sidewalk fully blocked (road works) for 12 s after the robot comes within 5 m: it
  # stops, waits, and goes on when it clears.
  - {type: box, position: [62.0, 0.5], size: [0.4, 3.0, 1.0], colour: [230, 120, 30],
     phase: guide, from_distance: 57.0, duration: 12.0}
  # A sign board 1.6 m up (its underside): the robot fits under it, the person does not.
  - {type: overhang, position: [68.0, 0.0], size: [0.1, 1.2, 0.6], bottom: 1.6,
     colour: [30, 90, 160], phase: guide}
  # A box just before the turning node.
  - {type: box, position: [75.8, 0.05], size: [0.5, 0.5, 0.7], colour: [150, 40, 140],
     phase: guide}

pedestrians:
  # path: [[x, y], ...] walked at speed (m/s) after standing `wait` s at the first point.
  # Body: legs as the follower's, the body above them up to `height`, `body_radius` wide.
  # Someone standing on the robot's line, who walks away to the planting 5 s after the robot
  # comes within 5 m.
  - {path: [[46.0, 0.0], [46.5, 2.8]], speed: 1.0, wait: 5.0, phase: guide,
     from_distance: 41.0}
  # Someone crossing the sidewalk in front of the robot, from the planting to the road.
  - {path: [[53.0, 2.8], [53.0, -2.0]], speed: 1.2, phase: guide, from_distance: 49.5,
     colour: [60, 110, 150]}

# The teach phase: the teacher walks behind at 1 m/s and ends the lesson near the route's end.
follower: {start_gap: 1.0, speed: [[0, 1.0]]}
hands:
  - {at_distance: 93.0, region: left_right, duration: 1.0}
guided_person: {speed: 0.9}     # the guide phase: the person walks behind at 0.9 m/s
