"""Robust depth of a blob from the aligned depth image.

The original read one depth pixel at the blob centre and used 0 ("no data") as a real distance, which put a
detection at the camera. Here the depth is the median of the valid pixels inside the blob's contour (only the
blob's bounding box is touched, so the cost does not grow with the image); 0 (16UC1) and NaN/inf/<= 0 (32FC1) are
invalid, as are values outside the sensor's range; a blob with too few valid pixels has no depth and is dropped.
"""

import math

import cv2
import numpy as np

from perception_formation.perception.image_encodings import DEPTH_ENCODINGS, DEPTH_MM, DEPTH_SCALE, LAYOUT


def check_depth_image(depth, encoding):
    """Raise ValueError unless `depth` is a non-empty H x W array of the dtype its encoding implies."""
    if encoding not in DEPTH_SCALE:
        raise ValueError("depth encoding must be one of %s, got %r" % (", ".join(DEPTH_ENCODINGS), encoding))
    depth = np.asarray(depth)
    if depth.ndim != 2 or depth.size == 0 or depth.dtype != LAYOUT[encoding][0]:
        raise ValueError("expected a non-empty H x W %s depth image, got %s %s" % (encoding, depth.shape, depth.dtype))


def blob_depth(depth, encoding, contour, bbox, min_valid_fraction=0.3, min_depth=0.0, max_depth=float("inf")):
    """Median depth [m] of the valid pixels inside `contour`, or None when fewer than `min_valid_fraction` of them
    are valid.

    `depth` is an H x W uint16 (16UC1, mm) or float32 (32FC1, m) image aligned with the colour image, `contour` a
    cv2 contour in image coordinates and `bbox` its bounding rectangle (x, y, w, h) as cv2.boundingRect gives it.
    """
    x, y, w, h = bbox
    rows, cols = depth.shape
    x0, y0, x1, y1 = max(0, x), max(0, y), min(cols, x + w), min(rows, y + h)
    if x1 <= x0 or y1 <= y0:
        return None
    inside = np.zeros((y1 - y0, x1 - x0), dtype=np.uint8)
    cv2.drawContours(inside, [contour], -1, 1, thickness=-1, offset=(-x0, -y0))
    values = depth[y0:y1, x0:x1][inside.view(bool)]
    if values.size == 0:
        return None
    scale = DEPTH_SCALE[encoding]
    if encoding == DEPTH_MM:  # compare in raw millimetres: no conversion of every pixel
        lo = max(1, int(math.ceil(min_depth / scale)))
        hi = int(math.floor(max_depth / scale)) if math.isfinite(max_depth) else 65535
        valid = values[(values >= lo) & (values <= hi)]
    else:  # NaN and inf first (comparing NaN warns on old numpy)
        valid = values[np.isfinite(values)]
        valid = valid[(valid > 0) & (valid >= min_depth) & (valid <= max_depth)]
    if valid.size == 0 or valid.size < min_valid_fraction * values.size:
        return None
    return _median(valid) * scale


def _median(values):
    """Median of a non-empty 1-D array (np.median without its NaN handling and overheads)."""
    n = values.size
    half = n // 2
    if n % 2:
        return float(np.partition(values, half)[half])
    part = np.partition(values, [half - 1, half])
    return 0.5 * (float(part[half - 1]) + float(part[half]))
