"""Split a coverage region into one part per live drone, equal in area, without a central planner.

DARP (Kapoutsis et al., J. Intell. Robot. Syst. 2017) asks for parts of equal area, each connected and suited to
complete, non-backtracking coverage. This is a simpler partition with the same goals for lanes that run along the
world x axis (see coverage_path): the region's cells are ordered row by row (y, then x) and cut into N runs of
consecutive cells whose sizes differ by at most one cell. Each part is then a band across the region whose edges
are grid rows (plus at most one partial row), so its boustrophedon lanes are long and its neighbours meet it
along one edge, not in a patchwork. Band k goes to the k-th name in sorted order, or, given a cost of each band to
each drone (control.coverage_search: the time from the drone's anchor to the end of the band's sweep), by the
assignment whose largest cost is the least, then its sum (DARP's parts near the robots' starts), unless it gains
less than MIN_GAIN_S on name order.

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

The result depends only on the cells to split, the set of names and the costs of the region's bands, so every drone
that shares them computes the same parts. The search splits the region's cells not yet seen in the merged coverage
map (control.coverage_search), so a new region that overlaps ground already seen, or the rest of the region when a
drone is lost, is shared out by the area left to cover.
"""

import numpy as np
from scipy.optimize import linear_sum_assignment

#: [s] an assignment by cost replaces name order only when its largest cost is at least this much smaller: a near
#: tie (three drones in a row across the bands, the outer two mirror images) keeps the plan of name order
MIN_GAIN_S = 1.0


def bands(region, count, cells=None):
    """`count` bands of the cells to split (`cells`, global indices; the region's cells by default), bottom to top:
    a list of (K_k, 2) arrays, every cell in exactly one, sizes differing by at most one cell."""
    cells = region.cell_indices() if cells is None else np.asarray(cells, dtype=int).reshape(-1, 2)
    order = np.lexsort((cells[:, 0], cells[:, 1]))  # by row j, then column i: the last key sorts first
    cells = cells[order]
    bounds = np.linspace(0, len(cells), count + 1).round().astype(int)
    return [cells[bounds[k] : bounds[k + 1]] for k in range(count)]


def sectors(region, count, cells=None, centre=(0.0, 0.0), start=0.0):
    """`count` sectors of the cells to split around `centre`, counter-clockwise from the angle `start` [rad]: a
    list of (K_k, 2) arrays, every cell in exactly one, sizes differing by at most one cell."""
    cells = region.cell_indices() if cells is None else np.asarray(cells, dtype=int).reshape(-1, 2)
    xy = region.centres(cells) - np.asarray(centre, dtype=float)
    angle = np.mod(np.arctan2(xy[:, 1], xy[:, 0]) - start, 2.0 * np.pi)
    order = np.lexsort((cells[:, 1], cells[:, 0], np.round(angle, 9)))
    cells = cells[order]
    bounds = np.linspace(0, len(cells), count + 1).round().astype(int)
    return [cells[bounds[k] : bounds[k + 1]] for k in range(count)]


def gap_angle(region, cells, centre):
    """[rad] the middle of the widest gap between the cells' angles around `centre` (where a crescent is cut)."""
    xy = region.centres(cells) - np.asarray(centre, dtype=float)
    if len(xy) == 0:
        return 0.0
    angle = np.sort(np.mod(np.arctan2(xy[:, 1], xy[:, 0]), 2.0 * np.pi))
    gaps = np.diff(np.concatenate([angle, [angle[0] + 2.0 * np.pi]]))
    k = int(np.argmax(gaps))
    return float(angle[k] + 0.5 * gaps[k])


def partition(region, names, cells=None, cost=None, ref=None, split=None):
    """{name: (K_n, 2) global cell indices} for the sorted, distinct `names`; every cell to split (`cells`, global
    indices; the region's cells by default) in exactly one part.

    Part sizes differ by at most one cell. A part is empty only when there are more names than cells. Without a
    `cost`, band k goes to the k-th name; with one (cost(name, band cells) -> seconds), by assign over the costs of
    the bands of the whole region: inputs every drone shares (the cells left to split differ a little between
    drones, their maps merging with the messages' latency), so every drone with the same region, names and cost
    makes the same assignment; band k of the cells to split then goes to the drone of the region's band k.
    """
    team = sorted(set(names))
    if not team:
        raise ValueError("partition needs at least one name")
    cut = split if split is not None else (lambda c: bands(region, len(team), c))
    parts = cut(region.cell_indices() if cells is None else cells)
    if cost is None:
        return dict(zip(team, parts))
    ref = cut(region.cell_indices() if ref is None else ref)
    matrix = np.array([[cost(name, band) for band in ref] for name in team], dtype=float)
    cols = assign(matrix)
    rows = np.arange(len(team))
    if matrix[rows, cols].max() > matrix[rows, rows].max() - MIN_GAIN_S:
        cols = rows  # name order unless the assignment shortens the longest cost by MIN_GAIN_S
    return {team[r]: parts[c] for r, c in enumerate(cols)}


def assign(cost):
    """Column of each row of the square `cost` matrix: the least largest cost (the team's part that ends last),
    then the least sum. Deterministic for a given matrix (the same on every drone that has the same inputs)."""
    cost = np.asarray(cost, dtype=float)
    levels = np.unique(cost)
    lo, hi = 0, len(levels) - 1
    while lo < hi:  # the smallest level at which every row has a column of cost <= level
        mid = (lo + hi) // 2
        over = (cost > levels[mid]).astype(float)
        rows, cols = linear_sum_assignment(over)
        if over[rows, cols].sum() == 0:
            hi = mid
        else:
            lo = mid + 1
    allowed = np.where(cost <= levels[lo], cost, cost.max() * len(cost) + 1.0)
    rows, cols = linear_sum_assignment(allowed)
    return cols[np.argsort(rows)]


def part_masks(region, parts):
    """{name: boolean mask over the region's box} of the parts (for plotting and tests)."""
    out = {}
    for name, cells in parts.items():
        mask = np.zeros(region.shape, dtype=bool)
        local = region.local(cells)
        mask[local[:, 0], local[:, 1]] = True
        out[name] = mask
    return out
