# A 20 m straight sidewalk with the curb on the right. See campus_loop.yaml for every key.
version: 1
name: straight short
seed: 3
route:
  centerline: [[-2.0, 0.5], [20.0, 0.5]]
  width: 3.0
  start_curb_distance: 1.0
curb: {side: right, height: 0.12, width: 0.15, colour: [196, 72, 58], texture: 0.12}
sidewalk: {colour: [168, 165, 158], texture: 0.08, tile: 0.9}
lighting:
  sun: {azimuth_deg: 140, elevation_deg: 55, intensity: 0.75}
  ambient: 0.35
follower:
  start_gap: 1.0
  speed: [[0, 1.0]]
hands:                          # the teacher ends the lesson near the end of the sidewalk
  - {at_distance: 16.0, region: left_right, duration: 1.0}
guided_person: {speed: 0.9}     # the guide phase: the person walks behind at 0.9 m/s
