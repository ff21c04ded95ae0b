"""The coverage map: which cells of the search region a camera has seen, and its compact shareable summary.

A drone marks the cells whose centres lie inside its camera footprint (from its odometry and the camera model,
shrunk by the edge margin, the part in which an object is wholly in the image), and merges the summaries the
other drones share. The map keeps what the camera saw within `pad` cells around the region's box as well: the
ground seen beyond the region's edge is known when the team moves on to the next region (its cells share the grid).
A summary is the seen cells as packed bits over the map's box of the global grid: (i0, j0, nx, ny, bytes), 172
bytes for the default 6 m disc with 0.5 m cells and the 6-cell pad of the D435 footprint at 5 m. Maps of the same
cell size merge whatever their boxes (the overlap is used), so a summary made for another region is still useful.
"""

import math

import numpy as np


class CoverageSummary:
    """Seen cells as packed bits (np.packbits of the (nx, ny) mask, row-major) over the box at (i0, j0)."""

    def __init__(self, cell, i0, j0, nx, ny, bits):
        self.cell = float(cell)
        self.i0, self.j0, self.nx, self.ny = int(i0), int(j0), int(nx), int(ny)
        self.bits = bytes(bits)

    def problem(self):
        """'' for a usable summary, else what is wrong with it."""
        if not (math.isfinite(self.cell) and self.cell > 0):
            return "cell size %r is not > 0" % (self.cell,)
        if self.nx < 0 or self.ny < 0 or self.nx * self.ny > 4_000_000:
            return "box %d x %d is negative or too large" % (self.nx, self.ny)
        if len(self.bits) != (self.nx * self.ny + 7) // 8:
            return "%d bytes of bits for a %d x %d box" % (len(self.bits), self.nx, self.ny)
        return ""

    def mask(self):
        bits = np.frombuffer(self.bits, dtype=np.uint8)
        return np.unpackbits(bits)[: self.nx * self.ny].reshape(self.nx, self.ny).astype(bool)


class CoverageMap:
    """Seen cells of one region (a CoverageRegion) and of `pad` cells around its box (the map's box: i0, j0, shape)."""

    def __init__(self, region, pad=0):
        if int(pad) < 0:
            raise ValueError("coverage map pad must be >= 0 cells, got %r" % (pad,))
        self.region = region
        self.pad = int(pad)
        self.i0, self.j0 = region.i0 - self.pad, region.j0 - self.pad
        self.shape = (region.shape[0] + 2 * self.pad, region.shape[1] + 2 * self.pad)
        self.seen = np.zeros(self.shape, dtype=bool)
        self._in_region = np.zeros(self.shape, dtype=bool)
        self._in_region[self.pad : self.pad + region.shape[0], self.pad : self.pad + region.shape[1]] = region.mask
        ii, jj = np.meshgrid(np.arange(self.shape[0]), np.arange(self.shape[1]), indexing="ij")
        self._centres = np.stack([(ii + self.i0 + 0.5) * region.cell, (jj + self.j0 + 0.5) * region.cell], axis=2)

    def mark(self, position, heading, half_x, half_y, whole_outside=False):
        """Mark the cells whose centres lie in the rectangle of half extents half_x, half_y along the body axes,
        centred at `position` (x, y) and turned by `heading` (in the whole box); the number of region cells newly
        seen. With `whole_outside`, a cell outside the region is marked only when it lies wholly in the rectangle:
        that ground is seen at the footprint's edge only, and a cell whose centre was seen may hide an object in its
        far half, in the next region (which may take it in) as well."""
        if not (half_x > 0 and half_y > 0):
            return 0
        p = np.asarray(position, dtype=float).reshape(-1)[:2]
        c, s = math.cos(heading), math.sin(heading)
        rel = self._centres - p
        along = np.abs(rel[..., 0] * c + rel[..., 1] * s)
        across = np.abs(-rel[..., 0] * s + rel[..., 1] * c)
        inside = (along <= half_x) & (across <= half_y)
        if whole_outside:
            inset = 0.5 * self.region.cell * (abs(c) + abs(s))  # half the cell's extent along either body axis
            wholly = (along <= half_x - inset + 1e-9) & (across <= half_y - inset + 1e-9)
            inside &= self._in_region | wholly
        new = int(np.sum(inside & ~self.seen & self._in_region))
        self.seen |= inside
        return new

    @property
    def fraction(self):
        """Share of the region's cells seen, in [0, 1] (1 for an empty region)."""
        total = self.region.cell_count
        return 1.0 if total == 0 else float(np.sum(self.seen & self._in_region)) / total

    @property
    def seen_area_m2(self):
        """[m^2] of the region seen."""
        return float(np.sum(self.seen & self._in_region)) * self.region.cell**2

    def is_seen(self, indices):
        """(K,) booleans: the cells with global indices (K, 2) (in the map's box) are seen."""
        local = np.asarray(indices, dtype=int).reshape(-1, 2) - np.array([self.i0, self.j0])
        return self.seen[local[:, 0], local[:, 1]] if len(local) else np.zeros(0, dtype=bool)

    def unseen_cells(self):
        """(K, 2) global indices of the region's cells not yet seen."""
        return np.argwhere(self._in_region & ~self.seen) + np.array([self.i0, self.j0])

    def summary(self):
        """The seen cells of the whole box."""
        return CoverageSummary(
            self.region.cell, self.i0, self.j0, self.shape[0], self.shape[1], np.packbits(self.seen).tobytes()
        )

    def merge(self, summary):
        """OR the summary's seen cells into this map (the overlap of the boxes); the number of cells newly seen.
        ValueError for a summary of another cell size or a malformed one."""
        problem = summary.problem()
        if problem:
            raise ValueError("coverage summary refused: %s" % problem)
        if abs(summary.cell - self.region.cell) > 1e-9:
            raise ValueError("coverage summary of cell size %g, the map's is %g" % (summary.cell, self.region.cell))
        other = summary.mask()
        lo_i, lo_j = max(self.i0, summary.i0), max(self.j0, summary.j0)
        hi_i = min(self.i0 + self.shape[0], summary.i0 + summary.nx)
        hi_j = min(self.j0 + self.shape[1], summary.j0 + summary.ny)
        if lo_i >= hi_i or lo_j >= hi_j:
            return 0
        box = (slice(lo_i - self.i0, hi_i - self.i0), slice(lo_j - self.j0, hi_j - self.j0))
        mine = self.seen[box]
        theirs = other[lo_i - summary.i0 : hi_i - summary.i0, lo_j - summary.j0 : hi_j - summary.j0]
        new = int(np.sum(theirs & ~mine & self._in_region[box]))
        mine |= theirs
        return new
