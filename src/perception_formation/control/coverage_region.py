"""The search region of the coverage search, as square cells of a grid anchored at the world origin.

A region is a disc around the search centre or a polygon, clipped to the safety area (inset by its margin). It is
held as the set of grid cells whose centres lie inside both. Cells make every later step exact and simple for any
simple polygon, convex or not: the area is a cell count, the partition splits cells, the coverage map marks
them. Cell (i, j) has its centre at ((i + 0.5) c, (j + 0.5) c) for cell size c, so drones that build the region
from the same inputs get the same cells, and two maps of the same cell size share their indices.
"""

import math

import numpy as np


def points_in_polygon(points, polygon):
    """Even-odd test of many points (K, 2) against a simple polygon (n, 2): a (K,) boolean array."""
    pts = np.asarray(points, dtype=float).reshape(-1, 2)
    a = np.asarray(polygon, dtype=float).reshape(-1, 2)
    b = np.roll(a, -1, axis=0)
    px, py = pts[:, 0:1], pts[:, 1:2]
    x1, y1, x2, y2 = a[None, :, 0], a[None, :, 1], b[None, :, 0], b[None, :, 1]
    straddle = (y1 > py) != (y2 > py)
    x_cross = x1 + (py - y1) * (x2 - x1) / np.where(straddle, y2 - y1, 1.0)
    return (np.sum(straddle & (px < x_cross), axis=1) % 2) == 1


class CoverageRegion:
    """Cells of the grid (cell size `cell` [m]) inside the region: a boolean mask over the box of cells
    i0 .. i0 + nx - 1, j0 .. j0 + ny - 1 (mask[i - i0, j - j0])."""

    def __init__(self, cell, i0, j0, mask):
        if not (math.isfinite(cell) and cell > 0):
            raise ValueError("cell size must be finite and > 0, got %r" % (cell,))
        self.cell = float(cell)
        self.i0, self.j0 = int(i0), int(j0)
        self.mask = np.asarray(mask, dtype=bool)
        if self.mask.ndim != 2:
            raise ValueError("region mask must be 2-D, got shape %r" % (self.mask.shape,))

    # -- construction ----------------------------------------------------------------------------------------
    @classmethod
    def from_polygon(cls, polygon, cell, safety_area=None, margin=0.0):
        """The cells whose centres are inside `polygon` (and admissible in `safety_area` with `margin`)."""
        poly = np.asarray(polygon, dtype=float)
        if poly.ndim != 2 or poly.shape[0] < 3 or poly.shape[1] != 2 or not np.all(np.isfinite(poly)):
            raise ValueError("region polygon must be >= 3 finite [x, y] points, got %r" % (polygon,))
        return cls._from_test(
            poly.min(axis=0), poly.max(axis=0), cell, lambda c: points_in_polygon(c, poly), safety_area, margin
        )

    @classmethod
    def from_disc(cls, center, radius, cell, safety_area=None, margin=0.0, touching=False):
        """The cells whose centres are within `radius` of `center` (and admissible in `safety_area`); with
        `touching`, every cell that reaches into the disc (so that every point of the disc lies in a region cell)."""
        c = np.asarray(center, dtype=float).reshape(-1)[:2]
        if not (np.all(np.isfinite(c)) and math.isfinite(radius) and radius > 0):
            raise ValueError("disc region needs a finite centre and radius > 0, got %r, %r" % (center, radius))
        half = 0.5 * cell if touching else 0.0

        def inside(p):
            nearest = np.maximum(np.abs(p - c) - half, 0.0)  # the cell's point nearest the centre
            return np.sum(nearest**2, axis=1) <= radius * radius

        return cls._from_test(c - radius - half, c + radius + half, cell, inside, safety_area, margin)

    @classmethod
    def _from_test(cls, lo, hi, cell, inside, safety_area, margin):
        if not (math.isfinite(cell) and cell > 0):
            raise ValueError("cell size must be finite and > 0, got %r" % (cell,))
        i0, j0 = int(math.floor(lo[0] / cell)), int(math.floor(lo[1] / cell))
        i1, j1 = int(math.floor(hi[0] / cell)), int(math.floor(hi[1] / cell))
        ii, jj = np.meshgrid(np.arange(i0, i1 + 1), np.arange(j0, j1 + 1), indexing="ij")
        centres = np.stack([(ii.ravel() + 0.5) * cell, (jj.ravel() + 0.5) * cell], axis=1)
        keep = inside(centres)
        if safety_area is not None:
            for k in np.nonzero(keep)[0]:
                keep[k] = safety_area.admissible_xy(centres[k, 0], centres[k, 1], margin)
        return cls(cell, i0, j0, keep.reshape(ii.shape))

    # -- reading ---------------------------------------------------------------------------------------------
    @property
    def shape(self):
        return self.mask.shape

    @property
    def cell_count(self):
        return int(self.mask.sum())

    @property
    def area_m2(self):
        return self.cell_count * self.cell * self.cell

    def key(self):
        """Identity of the region: equal for regions with the same cells (for caching plans)."""
        return (self.cell, self.i0, self.j0, self.mask.shape, np.packbits(self.mask).tobytes())

    def cell_indices(self):
        """(K, 2) global (i, j) of the region's cells, in row-major order of the mask."""
        local = np.argwhere(self.mask)
        return local + np.array([self.i0, self.j0])

    def centres(self, indices):
        """(K, 2) world centres of the cells with global indices (K, 2)."""
        return (np.asarray(indices, dtype=float).reshape(-1, 2) + 0.5) * self.cell

    def local(self, indices):
        """Mask indices (K, 2) of global cell indices (K, 2)."""
        return np.asarray(indices, dtype=int).reshape(-1, 2) - np.array([self.i0, self.j0])
