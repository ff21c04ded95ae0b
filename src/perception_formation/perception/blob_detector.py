"""Coloured-blob detection in one colour image, as the original BlobDet does it.

Pipeline (original defaults): 5x5 Gaussian blur, HSV conversion, one inclusive `inRange` mask per colour (bands
OR-ed), optionally a morphological open + close, `findContours` with RETR_TREE and CHAIN_APPROX_SIMPLE, and every
contour whose area exceeds `min_area` (200 px^2) becomes one blob; its centre is the centre of the minimum
enclosing circle of the contour simplified by Douglas-Peucker (epsilon 3 px, closed).

RETR_TREE is kept from the original on purpose (a KEEP item): a hole of more than `min_area` inside a plate is
itself a contour, so a plate with a hole gives two blobs of the same colour - the plate at the plate's centre and
the hole at the hole's centre (same centre for a centred hole, so the fused centroid is not biased by it).
`retrieval="external"` keeps only outer contours (one blob per plate) for worlds where that matters.

Every step after the blur only runs inside the bounding box of the pixels that could pass a band: a band needs
V = max(R, G, B) of the blurred pixel >= its lower V bound, and a blurred value never exceeds the largest of the
window it averages, so a pixel darker than every band's V bound in all channels, with only such pixels around it,
is in no mask. The box is widened by the blur's and the morphology's reach and a zero margin for findContours, so
the blobs are those of the whole image (a differential unit test checks it); on bare grass nothing is left to do.
"""

import collections

import cv2
import numpy as np

from perception_formation.perception.image_encodings import BGR8, COLOR_ENCODINGS, RGB8

#: one detected blob: colour label, centre (u = column, v = row) [px], enclosing radius [px], contour area [px^2],
#: the contour (N x 1 x 2 int32, image coordinates) and its bounding box (x, y, w, h)
Blob = collections.namedtuple("Blob", ["label", "u", "v", "radius", "area", "contour", "bbox"])

_TO_HSV = {RGB8: cv2.COLOR_RGB2HSV, BGR8: cv2.COLOR_BGR2HSV}
_TO_BGR = {RGB8: cv2.COLOR_RGB2BGR, BGR8: None}
_RETRIEVAL = {"tree": cv2.RETR_TREE, "external": cv2.RETR_EXTERNAL}

#: contour retrieval modes
RETRIEVAL_MODES = tuple(sorted(_RETRIEVAL))


def to_bgr(image, encoding):
    """The image as BGR (a copy for rgb8, the array itself for bgr8)."""
    code = _TO_BGR[encoding]
    return image if code is None else cv2.cvtColor(image, code)


class BlobDetector:
    """Finds the blobs of a list of ColorClasses in rgb8 or bgr8 images."""

    def __init__(self, colors, min_area=200.0, morphology=0, retrieval="tree", approx_epsilon=3.0, blur_kernel=5):
        if not colors:
            raise ValueError("need at least one colour")
        if not (min_area >= 0):
            raise ValueError("min_area must be >= 0, got %r" % (min_area,))
        if isinstance(morphology, bool) or not isinstance(morphology, int) or morphology < 0:
            raise ValueError("morphology must be 0 (off) or a kernel size in px, got %r" % (morphology,))
        if retrieval not in _RETRIEVAL:
            raise ValueError("retrieval must be one of %s, got %r" % (", ".join(RETRIEVAL_MODES), retrieval))
        if not (approx_epsilon >= 0):
            raise ValueError("approx_epsilon must be >= 0, got %r" % (approx_epsilon,))
        if blur_kernel != 0 and (blur_kernel < 1 or blur_kernel % 2 != 1):
            raise ValueError("blur_kernel must be 0 (off) or an odd size, got %r" % (blur_kernel,))
        self.colors = list(colors)
        self.min_area = float(min_area)
        self.retrieval = retrieval
        self.approx_epsilon = float(approx_epsilon)
        self.blur_kernel = int(blur_kernel)
        self._kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (morphology, morphology)) if morphology else None
        self._bands = [
            [(np.array(b.lower, dtype=np.uint8), np.array(b.upper, dtype=np.uint8)) for b in c.bands]
            for c in self.colors
        ]
        # channel values at or below this cannot reach any band's V after the blur (one level spare for rounding)
        self._dark = int(min(b.lower[2] for c in self.colors for b in c.bands)) - 2
        # how far a candidate pixel reaches into the masks (blur, then open + close), plus findContours' zero border
        self._reach = self.blur_kernel // 2 + 2 * morphology + 1

    def _validated(self, image, encoding):
        if encoding not in _TO_HSV:
            raise ValueError("colour encoding must be one of %s, got %r" % (", ".join(COLOR_ENCODINGS), encoding))
        image = np.asarray(image)
        if image.ndim != 3 or image.shape[2] != 3 or image.dtype != np.uint8 or image.size == 0:
            raise ValueError("expected a non-empty H x W x 3 uint8 image, got %s %s" % (image.shape, image.dtype))
        return image

    def candidate_box(self, image):
        """(x0, y0, x1, y1): the part of the image any mask can have a pixel in, with margins; None when none."""
        height, width = image.shape[:2]
        if self._dark < 0:
            return 0, 0, width, height
        dark = np.full(3, self._dark, dtype=np.uint8)
        bright = cv2.bitwise_not(cv2.inRange(image, np.zeros(3, dtype=np.uint8), dark))
        x, y, w, h = cv2.boundingRect(bright)
        if w == 0 or h == 0:
            return None
        r = self._reach
        return max(x - r, 0), max(y - r, 0), min(x + w + r, width), min(y + h + r, height)

    def hsv(self, image, encoding):
        """Blurred HSV image of an rgb8/bgr8 image (H x W x 3 uint8)."""
        image = self._validated(image, encoding)
        if self.blur_kernel:
            image = cv2.GaussianBlur(image, (self.blur_kernel, self.blur_kernel), 0)
        return cv2.cvtColor(image, _TO_HSV[encoding])

    def mask(self, hsv, index):
        """Binary mask (0/255) of colour number `index` in a blurred HSV image."""
        bands = self._bands[index]
        mask = cv2.inRange(hsv, bands[0][0], bands[0][1])
        for lower, upper in bands[1:]:
            mask = cv2.bitwise_or(mask, cv2.inRange(hsv, lower, upper))
        if self._kernel is not None:
            mask = cv2.morphologyEx(mask, cv2.MORPH_OPEN, self._kernel)
            mask = cv2.morphologyEx(mask, cv2.MORPH_CLOSE, self._kernel)
        return mask

    def blobs_in_mask(self, mask, label, offset=(0, 0)):
        """Every contour of `mask` above the area threshold, as Blobs labelled `label` (`offset`: of the mask's
        top-left pixel in the image)."""
        contours = cv2.findContours(mask, _RETRIEVAL[self.retrieval], cv2.CHAIN_APPROX_SIMPLE, offset=offset)[-2]
        blobs = []
        for contour in contours:
            area = cv2.contourArea(contour)
            if area <= self.min_area:
                continue
            simplified = cv2.approxPolyDP(contour, self.approx_epsilon, True)
            (u, v), radius = cv2.minEnclosingCircle(simplified)
            blobs.append(
                Blob(label, float(u), float(v), float(radius), float(area), contour, cv2.boundingRect(contour))
            )
        return blobs

    def detect(self, image, encoding, whole=False):
        """All blobs of all colours in an rgb8/bgr8 image, colour by colour in the order of the colour list
        (`whole`: process the whole image, not only the candidate box; the same blobs, for the tests)."""
        image = self._validated(image, encoding)
        box = (0, 0, image.shape[1], image.shape[0]) if whole else self.candidate_box(image)
        if box is None:
            return []
        x0, y0, x1, y1 = box
        # the blur of the crop differs from the image's only in its margin, where no pixel reaches a band
        hsv = self.hsv(image[y0:y1, x0:x1], encoding)
        blobs = []
        for index, color in enumerate(self.colors):
            blobs.extend(self.blobs_in_mask(self.mask(hsv, index), color.name, offset=(x0, y0)))
        return blobs

    def draw(self, bgr, blobs):
        """Draw blobs onto a BGR image in place, as the original's debug image (dot + enclosing circle)."""
        colors = {c.name: c.draw_bgr for c in self.colors}
        for blob in blobs:
            centre = (int(round(blob.u)), int(round(blob.v)))
            color = colors.get(blob.label, (255, 255, 255))
            cv2.circle(bgr, centre, 5, color, -1)
            cv2.circle(bgr, centre, max(1, int(round(blob.radius))), color, 2)
        return bgr
