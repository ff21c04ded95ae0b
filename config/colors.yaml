# BlobDet colour table and colour sets (loaded as private parameters of blob_det).
# HSV in OpenCV's scale: H 0-180, S and V 0-255; every range [low, high] is inclusive; a colour is the union of its
# bands (red needs two because hue wraps around 0/180). draw_bgr is only the colour of the debug image.
# Defaults = the original BlobDet's table; hue 170 belongs to both red and purple, as in the original.
# A user file may override single colours (colors/<name>) or add sets; colours not given keep these values.
color_set: ground            # which entry of color_sets to search for
color_sets:
  ground: [red, blue, purple]
  water: [red, purple, orange]
colors:
  red:
    bands:
      - {h: [0, 10], s: [50, 255], v: [200, 255]}
      - {h: [170, 180], s: [50, 255], v: [200, 255]}
    draw_bgr: [0, 0, 255]
  blue:
    bands:
      - {h: [75, 130], s: [75, 255], v: [177, 255]}
    draw_bgr: [255, 100, 0]
  orange:
    bands:
      - {h: [15, 25], s: [75, 255], v: [177, 255]}
    draw_bgr: [13, 143, 255]
  yellow:
    bands:
      - {h: [25, 35], s: [100, 255], v: [177, 255]}
    draw_bgr: [0, 255, 255]
  green:
    bands:
      - {h: [35, 75], s: [100, 255], v: [177, 255]}
    draw_bgr: [0, 255, 0]
  purple:
    bands:
      - {h: [140, 170], s: [50, 255], v: [200, 255]}
    draw_bgr: [255, 0, 255]
