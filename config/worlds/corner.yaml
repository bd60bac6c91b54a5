# A sidewalk corner: 15 m straight, then a right turn (the curb is on the inside of it).
# See campus_loop.yaml for every key.
version: 1
name: corner
seed: 5
route:
  centerline: [[-2.0, 0.75], [15.0, 0.75], [15.0, -12.0]]
  width: 3.5
  start_curb_distance: 1.0
curb: {side: right, height: 0.14, width: 0.15, colour: [200, 190, 60], texture: 0.1}
sidewalk: {colour: [150, 150, 152], texture: 0.1, tile: 1.0}
planting: {colour: [70, 120, 55], texture: 0.35}
lighting:
  sun: {azimuth_deg: -60, elevation_deg: 40, intensity: 0.8}
  ambient: 0.3
follower:
  start_gap: 1.5
  speed: [[0, 0.9]]
hands:                          # the teacher ends the lesson on the second stretch
  - {at_distance: 24.0, region: left_right, duration: 1.0}
guided_person: {speed: 0.8}     # the guide phase: the person walks behind at 0.8 m/s
