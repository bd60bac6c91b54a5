# The thesis's rectangular extraction windows (§5.3.4 for the curb, §6.2.2 for obstacles), as
# printed, for comparison with the windows omniguide derives from angles and the camera model
# (`omniguide perceive --thesis-windows config/thesis_windows.yaml --annotate out.png` draws
# both). Corners are [left, top, right, bottom] pixels in the thesis's own image; the printed
# "sizes" disagree with the corners (e.g. 701..755 is 54 px wide, printed "46 by 54"), so the
# corners are taken as the truth. azimuth_deg is the printed span in the thesis's ICS.
# These rectangles never drive detection: they belong to one image size and one mount.
version: 1
windows:
  - {name: lateral, azimuth_deg: [223, 256], small: [701, 713, 755, 759], big: [463, 932, 685, 1116]}
  - {name: frontal, azimuth_deg: [244, 299], small: [753, 730, 811, 798], big: [692, 929, 882, 1124]}
  - {name: obstacle, azimuth_deg: [143, 285], small: [727, 735, 822, 810], big: [633, 936, 903, 1113]}
