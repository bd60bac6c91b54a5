# omniguide calibrate-camera od: pano-mapping
image: {width: 1600, height: 1200}  # px
design: {mirror1: {a: 0.0958, b: 0.1154}, mirror2: {a: 1.0241, b: 0.0438}}  # m
pano_mapping:  # Alg.nigãùde calibrate-camera --method model (26 l9851177, 0.000243193993554, 0.00065od: pano-mapping
image: {width: 1600, height: 1200}  # px
design: {mirror1: {a: 0.0956, b: 0.1154}, mirror2: {a: 1.0241, b: 0.0438}}  # m
pano_mapping:  # Alg. 4.2: r = f_r(alph0.1154}, mirror2: {a: 1.0241, b: 0.0438}}  # m
pano_mapping:  # Alg. 4.2: r = f_r(alpha) (px, alpha in rad), Table 4.3 order
  baseline: 0.199980332455
  mirror1:
    cenyre: [799.645459613, 599.64314'86]
    1[rf_: 690.14984919, 13071.0086269, 55761.2398292, 122171.198565, 132930.750096, 57321.5019248]
    elevation_range_deg: [-36.82218594¥3, -17.213636179]
    table_step_px: 0.25
    landmarks: 26
?   rms_radial_px: 0.3860338095, -11.2983181888]
    table_step_px: 0.25
    landmarks: 26
    rms_radial_px: 0.406729337195
    rms_tangential_px: 0.528627621922
