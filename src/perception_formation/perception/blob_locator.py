"""One synchronised RGB-D frame -> coloured detections in the world frame, each with its covariance.

This is BlobDet's whole per-frame computation without ROS: blobs in the colour image, robust depth of each from
the aligned depth image, back-projection and covariance through the camera. A blob without a valid depth is
dropped (never placed at the camera). Inconsistent input (sizes, encodings, pose) raises ValueError so that the
caller can drop the frame with a warning.
"""

import collections

from perception_formation.perception.depth import blob_depth, check_depth_image

#: one located blob: colour label, position (3,) and covariance (3, 3) in the world frame [m, m^2], contour area
#: [px^2], centre pixel (u = column, v = row) and the depth along the optical axis [m]
WorldDetection = collections.namedtuple(
    "WorldDetection", ["label", "position", "covariance", "area", "u", "v", "depth"]
)


class BlobLocator:
    """BlobDetector + depth + RGBDCamera."""

    def __init__(self, detector, min_valid_fraction=0.3):
        if not (0.0 < min_valid_fraction <= 1.0):
            raise ValueError("min_valid_fraction must be in (0, 1], got %r" % (min_valid_fraction,))
        self.detector = detector
        self.min_valid_fraction = float(min_valid_fraction)

    def process(self, color, color_encoding, depth, depth_encoding, camera, rotation, translation):
        """(detections, blobs) of one frame; `rotation`/`translation` map the optical frame into the world frame.

        `blobs` are all blobs seen in the colour image (for drawing), `detections` those with a valid depth.
        """
        check_depth_image(depth, depth_encoding)
        if color.shape[:2] != depth.shape:
            raise ValueError(
                "colour %dx%d and depth %dx%d sizes differ"
                % (color.shape[1], color.shape[0], depth.shape[1], depth.shape[0])
            )
        intr = camera.intrinsics
        if (intr.width, intr.height) != (color.shape[1], color.shape[0]):
            raise ValueError(
                "camera_info is for %dx%d, image is %dx%d" % (intr.width, intr.height, color.shape[1], color.shape[0])
            )
        blobs = self.detector.detect(color, color_encoding)
        kept, depths = [], []
        for blob in blobs:
            d = blob_depth(
                depth,
                depth_encoding,
                blob.contour,
                blob.bbox,
                self.min_valid_fraction,
                camera.model.min_depth,
                camera.model.max_depth,
            )
            if d is not None:
                kept.append(blob)
                depths.append(d)
        if not kept:
            return [], blobs
        points, covs = camera.locate([b.u for b in kept], [b.v for b in kept], depths, rotation, translation)
        detections = [
            WorldDetection(b.label, points[i], covs[i], b.area, b.u, b.v, depths[i]) for i, b in enumerate(kept)
        ]
        return detections, blobs
