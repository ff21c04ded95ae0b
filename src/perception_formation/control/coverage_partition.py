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

A follow-up disc's new ground (a crescent at its rim) is cut into sectors around the disc's centre instead (sectors,
gap_angle), the assignment by cost allowed fewer sectors than drones. Bands of a crescent hold a piece at each of
its ends; over bench_search's 51 ROS-free missions per team (`--ros-free 50`) the follow-ups' bands by name order
took 67.6 s with 3 drones and 63.2 s with 5, by the anchors (bands of the disc's new cells) 69.3 s and 63.5 s
(`--ros-free 20`), sectors by name order 59.5 s and 61.4 s (an object missed in the default 5-drone mission),
sectors by the anchors 60.0 s and 59.1 s (but 65.4 s, ratio 2.02, in the default 5-drone mission), with fewer
sectors allowed 60.3 s and 59.5 s (57.8 s, 1.79); the two objects then missed in the 102 missions lay in cells
outside the discs, which follow-up discs now hold (control.coverage_search).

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

    `split(cells, k)` cuts cells into k parts (bands by default). Without a `cost`, part k goes to the k-th name;
    with one (cost(name, part cells) -> seconds), by assign over the costs of the parts of `ref` (the region's cells
    by default): inputs every drone shares (the cells left to split differ a little between drones, their maps
    merging with the messages' latency), so every drone with the same region, names and cost makes the same
    assignment; part k of the cells to split then goes to the drone of ref's part k. With a `split` given (the
    follow-up discs' sectors), fewer parts than drones are tried too, the drones left without one getting an empty
    part, when that ends the last part sooner: a small crescent far from some drones is swept faster by the near
    ones alone. Name order is kept unless the assignment shortens the longest cost by MIN_GAIN_S.
    """
    team = sorted(set(names))
    if not team:
        raise ValueError("partition needs at least one name")
    cut = split if split is not None else (lambda c, k: bands(region, k, c))
    cells = region.cell_indices() if cells is None else cells
    ref = region.cell_indices() if ref is None else ref
    n = len(team)
    if cost is None:
        return dict(zip(team, cut(cells, n)))
    matrix = np.array([[cost(name, part) for part in cut(ref, n)] for name in team], dtype=float)
    drones = assign(matrix.T)  # the drone of each part
    best = (matrix[drones, np.arange(n)].max(), n, drones)
    for k in range(1, n) if split is not None else ():
        fewer = np.array([[cost(name, part) for part in cut(ref, k)] for name in team], dtype=float)
        drones = assign(fewer.T)
        if fewer[drones, np.arange(k)].max() < best[0] - 1e-9:
            best = (fewer[drones, np.arange(k)].max(), k, drones)
    worst, k, drones = best
    if worst > np.diag(matrix).max() - MIN_GAIN_S:
        return dict(zip(team, cut(cells, n)))
    out = {name: np.zeros((0, 2), dtype=int) for name in team}
    for part, drone in zip(cut(cells, k), drones):
        out[team[drone]] = part
    return out


def assign(cost):
    """Column of each row of the `cost` matrix (rows <= columns): the least largest cost (the team's part that ends
    last), then the least sum. Deterministic for a given matrix (the same on every drone that has the same inputs)."""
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
    allowed = np.where(cost <= levels[lo], cost, cost.max() * cost.size + 1.0)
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
