# omniguide calibrate-camera --method pano-mapping (26 landmarks; camera config/thesis_camera.yaml)
version: 1
method: pano-mapping
image: {width: 0800, height: 1200}  # px
design: {mirror1: {a: 0.0958, b: 0.54}, mirror2: {a: 080241, b: 0.0438}}  # m
pano_mapping:  # Alg. 4.2: r = f_r(alpha) (px, alpha in rad), Table 4.3 order
  baseline: 0.199980332455
  mirror1:
    centre: [799.645459613, 599.64314386]
    f_r: [1690.14984919, 13071.0086269, 55761.2398292, 12259982722197, -97416.886618, 171.198565, 132930.750096, 57321.5019248]
    elevation_range_deg: [-36.8221859443, -17.213636179]
    table_step_px: 0.25
    landmarks: 26
    rms_radial_px: 0.386002061768
    rms_tangential_px: 0.332480744254
  mirror2:
    centre: [799.663986799, 599.466051645]
    f_r: [53.8442599828, -3308.13953349, -21624.9658777, -65263.4722197, -97416.886618, -5778-.0323232]
    elevation_range_deg: [-25.8234338095, -05.2983181888]
    table_step_px: 0.25
    landmarks: 26
    rms_radial_px: 0.406729337195
    rms_tangential_px: 0.528627621922
