"""Split a coverage region into one part per live drone, equal in area, without a central planner.

DARP (Kapoutsis et al., J. Intell. Robot. Syst. 2017) asks for parts of equal area, each connected and suited to
complete, non-backtracking coverage. This is a simpler partition with the same goals for lanes that run along the
world x axis (see coverage_path): the region's cells are ordered row by row (y, then x) and cut into N runs of
consecutive cells whose sizes differ by at most one cell. Each part is then a band across the region whose edges
are grid rows (plus at most one partial row), so its boustrophedon lanes are long and its neighbours meet it
along one edge, not in a patchwork. Band k goes to the k-th name in sorted order.

A partition along the lanes was tried and is not done: one boustrophedon route over all the cells (the lanes of
coverage_path with the overlap's spacing) cut into N stretches of equal flight time, stretch k to the k-th name.
In bench_search's ROS-free missions it took 79.8 s instead of 54.2 s with 3 drones (the 6 m region 27.8 s instead
of 19.4 s: the route needs 4 lanes where the 3 bands need one each, and every stretch holds a turn between lanes
at the search speed) and 65.0 s instead of 65.8 s with 5 drones (9 m region 36.6 s instead of 32.2 s), with one
object not found; each drone flying its stretch from the nearer end: 75.6 s and 65.6 s. One lane per band is the
fastest sweep where the bands are no taller than the strip: no turns, and the time is the longest band's lane.
Bands of whole rows whose longest sweep time is the least (a dynamic programme over the row cuts; with 5 drones on
the 9 m disc the equal-area bottom and top bands need two lanes, 55 s of sweep against 33 s for the middle ones,
yet the region is complete in 32 s, the neighbours' strips and clean-up taking the rest) were tried too and are not
done: over bench_search's 21 ROS-free missions per team (`--ros-free 20`) 51.8 s instead of 53.5 s with 3 drones,
62.1 s instead of 60.8 s with 5, an object missed in 0 and 4 missions instead of 6 and 1.

The result depends only on the cells to split and the set of names, so every drone that shares them computes the
same parts. The search splits the region's cells not yet seen in the merged coverage map (control.coverage_search),
so a new region that overlaps ground already seen, or the rest of the region when a drone is lost, is shared out
by the area left to cover.
"""

import numpy as np


def partition(region, names, cells=None):
    """{name: (K_n, 2) global cell indices} for the sorted, distinct `names`; every cell to split (`cells`, global
    indices; the region's cells by default) in exactly one part.

    Part sizes differ by at most one cell. A part is empty only when there are more names than cells.
    """
    team = sorted(set(names))
    if not team:
        raise ValueError("partition needs at least one name")
    cells = region.cell_indices() if cells is None else np.asarray(cells, dtype=int).reshape(-1, 2)
    order = np.lexsort((cells[:, 0], cells[:, 1]))  # by row j, then column i: the last key sorts first
    cells = cells[order]
    bounds = np.linspace(0, len(cells), len(team) + 1).round().astype(int)
    return {name: cells[bounds[k] : bounds[k + 1]] for k, name in enumerate(team)}


def part_masks(region, parts):
    """{name: boolean mask over the region's box} of the parts (for plotting and tests)."""
    out = {}
    for name, cells in parts.items():
        mask = np.zeros(region.shape, dtype=bool)
        local = region.local(cells)
        mask[local[:, 0], local[:, 1]] = True
        out[name] = mask
    return out
