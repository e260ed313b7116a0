"""The colony's search space: f layer planes perpendicular to the start-goal axis, their free nodes, and the
clear segments between consecutive layers (precomputed once per scenario and layout, then only indexed).

Geometry. u is the horizontal unit vector from start to goal, n = u rotated +90 deg, D_h the horizontal gap.
Layer g = 1..f is the vertical plane at s_g = g D_h / (f + 1) along u; its nodes sit at lateral offsets
v = k * lateral_step (k integer, so v = 0 is on the axis) inside the area, and at altitudes
z0 + j * vertical_step (z0 = lowest terrain + clearance, up to the ceiling). A node exists where
``Scenario.is_free`` says so. Layer 0 is the start, layer f + 1 the goal (both at v = 0).

Edges. An edge joins a node of layer g to a node of layer g + 1 when its lateral offset keeps the leg within
``max_heading_offset_deg`` of the axis, it respects the climb and dive limits, and its segment clears the terrain:
the ground is sampled (``Terrain.height_at``, at half the scenario's dense-check spacing) once per pair of columns,
and the segment must stay ``clearance + margin_m`` above every sample (exact in the altitudes, so no segment is
sampled twice). Weather cores, no-fly zones and spheres, when the scenario has any, are tested on the samples of
the edges that passed, with the scenario's own tests (``Scenario.violation_codes``, the obstacles' predicates),
only where a sample can meet an obstacle (``_obstacle_filter``). Nodes from which no chain of edges reaches
the goal are pruned (backward pass), and a second backward pass over binned headings (the turn lookahead) marks
the edges after which the goal stays reachable within the turn limit. The planner re-checks every new best path
with ``Scenario.first_violation`` and bans, for the rest of that plan, any leg the scenario rejects.

In the air (a forecast wind or an objective other than the ISAA cost, ``planners.air``), every clear edge is flown
once by the flight model, as ``fly_legs`` flies it at t = 0 (by its compiled leg, ``_kernel.flown_edges``): the
edges that cannot be flown in the wind are dropped before the backward passes, and each edge's cost is the flight
model's cost under the objective, over ``cost_unit`` (metres, the colony's scale); in still air under the ISAA
cost the cost of an edge is its length (the paper's objective).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from planners.aco import _kernel as kernel
from planners.aco.heuristic import step_distance, target_distance, vector_angle
from planners.air import cost_unit, in_air
from planners.search.air import leg_table
from uav_env.world.flight import threat_drifts
from uav_env.world.scenario import Scenario


@dataclass(frozen=True, eq=False)
class Layer:
    """The nodes of one layer: ``points`` (n, 3) metres, ``k`` (n,) lateral index, ``viable`` (n,) bool (a chain of
    edges reaches the goal), ``width`` metres (diagonal of the node box, for eq. 13), ``s`` metres along the axis."""

    points: np.ndarray
    k: np.ndarray
    viable: np.ndarray
    width: float
    s: float


@dataclass(frozen=True, eq=False)
class Edges:
    """CSR edges from layer g to layer g + 1: source i's edges are ``indptr[i]:indptr[i+1]``; per edge ``target``
    (node index in layer g + 1), ``length`` (m), ``phi`` (heading relative to the axis, rad), ``theta`` (eq. 7
    angle at the target, rad), ``cost`` (what the colony minimises, metres: the length in still air under the ISAA
    cost, else the flight model's cost under the objective over ``planners.air.cost_unit``), ``turn_ok`` (an ant
    arriving by this edge can still reach the goal within the turn limit: the turn lookahead) and ``theta_mean`` per
    source (mean theta over its edges, rad)."""

    indptr: np.ndarray
    target: np.ndarray
    length: np.ndarray
    phi: np.ndarray
    theta: np.ndarray
    theta_mean: np.ndarray
    cost: np.ndarray
    turn_ok: np.ndarray


@dataclass(frozen=True, eq=False)
class LayerGraph:
    """Layers 0..f+1 (start, the f planes, goal) and the edges between consecutive layers; ``wind_closed`` clear
    edges were dropped because they cannot be flown in the wind, and ``wind_blocked`` says that those alone cut the
    start from the goal."""

    layers: tuple[Layer, ...]
    edges: tuple[Edges, ...]
    axis: np.ndarray
    normal: np.ndarray
    wind_closed: int = 0
    wind_blocked: bool = False

    @property
    def reachable(self) -> bool:
        """True when a chain of clear edges joins the start to the goal."""
        return bool(self.layers[0].viable[0])

    @property
    def turn_reachable(self) -> bool:
        """True when such a chain also keeps every heading change within the turn limit."""
        return bool(self.edges[0].turn_ok.any())

    @property
    def n_edges(self) -> int:
        return int(sum(len(e.target) for e in self.edges))


def _lateral_range(scenario: Scenario, origin: np.ndarray, normal: np.ndarray, step: float) -> tuple[int, int]:
    """Integer range [k_lo, k_hi] of lateral offsets k * step keeping origin + v * normal inside the area."""
    lo, hi = -np.inf, np.inf
    w, h = scenario.terrain.extent
    for o, nrm, size in ((origin[0], normal[0], w), (origin[1], normal[1], h)):
        if abs(nrm) < 1e-12:
            continue
        a, b = (0.0 - o) / nrm, (size - o) / nrm
        lo, hi = max(lo, min(a, b)), min(hi, max(a, b))
    return math.ceil(lo / step - 1e-9), math.floor(hi / step + 1e-9)


def _make_layer(points: np.ndarray, k: np.ndarray, s: float) -> Layer:
    box = points.max(axis=0) - points.min(axis=0) if len(points) else np.zeros(3)
    width = float(np.linalg.norm(box)) or 1.0
    return Layer(points, k, np.zeros(len(points), dtype=bool), width, s)


def _columns(k: np.ndarray) -> tuple[int, np.ndarray]:
    """(k_min, colptr) of nodes sorted by k: column c = k_min + c holds nodes colptr[c]:colptr[c+1]."""
    kmin = int(k.min())
    counts = np.bincount(k - kmin)
    return kmin, np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)


def _edges(
    scenario: Scenario,
    a: Layer,
    b: Layer,
    axis: np.ndarray,
    normal: np.ndarray,
    lateral_step: float,
    k_off: int,
    margin_m: float,
) -> tuple[np.ndarray, np.ndarray]:
    """(indptr, target) of the clear edges a -> b (terrain, climb and dive by the kernel; other obstacles after)."""
    lim = scenario.limits
    ds = b.s - a.s
    spacing = 0.5 * scenario.sample_spacing
    nt = math.ceil(math.hypot(ds, k_off * lateral_step) / spacing) + 1
    t = np.linspace(0.0, 1.0, nt)
    cols, a_col = np.unique(a.k, return_inverse=True)
    offsets = np.arange(-k_off, k_off + 1)
    start_xy = scenario.start[:2]
    pa = start_xy + a.s * axis + (cols[:, None] * lateral_step)[..., None] * normal  # (n_cols, 1, 2)
    pb = start_xy + b.s * axis + ((cols[:, None] + offsets[None, :]) * lateral_step)[..., None] * normal
    b_kmin, b_colptr = _columns(b.k)
    cb = cols[:, None] + offsets[None, :] - b_kmin
    need = (cb >= 0) & (cb < len(b_colptr) - 1)
    need[need] = np.diff(b_colptr)[cb[need]] > 0  # the kernel skips the empty target columns unread
    ground = _ground_profiles(scenario, pa, pb, t, need)
    indptr, target = kernel.clear_edges(
        a_col.astype(np.int64), a.k.astype(np.int64), a.points[:, 2].copy(), np.ascontiguousarray(ground), t,
        b_kmin, b_colptr, b.points[:, 2].copy(), float(ds), float(lateral_step), int(k_off),
        lim.min_clearance_m + margin_m, math.tan(lim.max_climb), math.tan(lim.max_dive),
    )  # fmt: skip
    if scenario.weather or scenario.spheres or scenario.no_fly:
        indptr, target = _obstacle_filter(scenario, a, b, indptr, target, t)
    return indptr, target


def _ground_profiles(scenario: Scenario, pa: np.ndarray, pb: np.ndarray, t: np.ndarray, need: np.ndarray) -> np.ndarray:
    """Terrain height (n_cols, n_o, nt) at the samples pa + t (pb - pa), clipped into the area, of the horizontal
    segments from the source columns pa (n_cols, 1, 2) to the target columns pb (n_cols, n_o, 2) where ``need``
    (n_cols, n_o) (+inf elsewhere)."""
    ground = np.full((*need.shape, len(t)), np.inf)
    c, o = np.nonzero(need)
    d = pb[c, o] - pa[c, 0]
    xy = []
    for k in (0, 1):  # one contiguous (n_need, nt) array per coordinate
        v = pa[c, 0, k, None] + t[None, :] * d[:, k, None]
        xy.append(np.clip(v, 0.0, scenario.terrain.extent[k], out=v))
    ground[c, o] = scenario.terrain.height_at(*xy)
    return ground


# Margin (m) of the geometric culls of ``_obstacle_filter``, far above the rounding of a sample (~1e-10 m at 100 km).
_TOL_M = 0.01


def _obstacle_filter(
    scenario: Scenario, a: Layer, b: Layer, indptr: np.ndarray, target: np.ndarray, t: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Drop the edges p -> q with a sample p + t (q - p) (``t`` as for the terrain) that the scenario rejects for
    anything but the terrain (checked already): ``Scenario.violation_codes`` with the ground at -inf, non-zero
    outside the area, above the ceiling, in a weather core, a no-fly zone or a sphere.

    The answer of testing every sample of every edge, for a fraction of the work. Nodes of a column share their
    x, y, so the edges between two columns share their horizontal samples (a line, ``_line_hits``): the tests that
    depend on x, y only (inside the area; the cores of cells without a top; no-fly zones without floor and top)
    run once per line, with the scenario's own predicates, on the samples that can lie within ``_TOL_M`` of the
    obstacle's disc (the others provably miss it). The tests that depend on z too (the ceiling; cells with a top,
    bounded no-fly zones, spheres) can only fail on edges that reach within ``_TOL_M`` of the ceiling (all their
    samples) or cross the obstacle's disc within its altitude band (the samples in the disc): those samples go to
    ``Scenario.violation_codes``."""
    if len(target) == 0:
        return indptr, target
    src = np.repeat(np.arange(len(a.points)), np.diff(indptr))
    # The lines: distinct (source x, y, target x, y), compared bitwise.
    ua, inv_a = _unique_xy(a.points)
    ub, inv_b = _unique_xy(b.points)
    key = inv_a[src] * len(ub) + inv_b[target]
    line_of = np.full(len(ua) * len(ub), -1, dtype=np.int64)
    line_of[key] = 0
    lines = np.flatnonzero(line_of == 0)
    line_of[lines] = np.arange(len(lines))
    eline = line_of[key]  # the line of each edge
    p, q = ua[lines // len(ub)], ub[lines % len(ub)]
    xy_only, z_bands = _discs(scenario)
    bad = _line_hits(scenario, p, q, t, xy_only)[eline]

    # The tests in z, on the samples of the edges where they can fail.
    nt, ceiling = len(t), scenario.limits.ceiling_m
    if not z_bands and max(a.points[:, 2].max(), b.points[:, 2].max()) <= ceiling - _TOL_M:
        return _filter(indptr, target, ~bad)
    za, zb = a.points[src, 2], b.points[target, 2]
    z_min, z_max = np.minimum(za, zb), np.maximum(za, zb)
    e_lo = np.full(len(target), nt, dtype=np.int64)
    e_hi = np.full(len(target), -1, dtype=np.int64)
    near = z_max > ceiling - _TOL_M
    e_lo[near], e_hi[near] = 0, nt - 1
    for cx, cy, r, z_lo, z_hi in z_bands:
        s_lo, s_hi = _disc_window(p, q, t, cx, cy, r + _TOL_M)
        e = np.flatnonzero((s_lo[eline] <= s_hi[eline]) & (z_max >= z_lo - _TOL_M) & (z_min <= z_hi + _TOL_M))
        e_lo[e] = np.minimum(e_lo[e], s_lo[eline[e]])
        e_hi[e] = np.maximum(e_hi[e], s_hi[eline[e]])
    check = np.flatnonzero((e_lo <= e_hi) & ~bad)
    ends = np.cumsum(e_hi[check] - e_lo[check] + 1)
    lo = 0
    while lo < len(check):  # about 2M samples at a time
        hi = max(lo + 1, int(np.searchsorted(ends, (ends[lo - 1] if lo else 0) + 2_000_000, side="right")))
        ee, ss = _window_samples(check[lo:hi], e_lo, e_hi)
        x, y = _line_samples(p, q, t, eline[ee], ss)
        z = za[ee] + t[ss] * (zb[ee] - za[ee])
        codes = scenario.violation_codes(x, y, z, ground=np.full(len(z), -np.inf))
        bad[ee[codes != 0]] = True
        lo = hi
    return _filter(indptr, target, ~bad)


def _line_hits(scenario: Scenario, p: np.ndarray, q: np.ndarray, t: np.ndarray, xy_only: list) -> np.ndarray:
    """(n_lines,) True where a sample of the horizontal line p -> q is outside the area or inside one of the
    ``xy_only`` obstacles (``_discs``)."""
    w, h = scenario.terrain.extent
    hit = np.zeros(len(p), dtype=bool)
    lo, hi = np.minimum(p, q), np.maximum(p, q)
    # Both ends at least _TOL_M inside the area: so is every sample (convexity); test the others in full.
    rim = np.flatnonzero(np.any(lo < _TOL_M, axis=1) | (hi[:, 0] > w - _TOL_M) | (hi[:, 1] > h - _TOL_M))
    ii, ss = np.repeat(rim, len(t)), np.tile(np.arange(len(t)), len(rim))
    x, y = _line_samples(p, q, t, ii, ss)
    hit[ii[~scenario.terrain.contains(x, y)]] = True
    for cx, cy, r, inside in xy_only:
        s_lo, s_hi = _disc_window(p, q, t, cx, cy, r + _TOL_M)
        ii, ss = _window_samples(np.flatnonzero(s_lo <= s_hi), s_lo, s_hi)
        x, y = _line_samples(p, q, t, ii, ss)
        hit[ii[inside(x, y)]] = True
    return hit


def _unique_xy(points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The distinct (x, y) of ``points`` (compared bitwise) and the index of each point's."""
    xy = np.ascontiguousarray(points[:, :2])
    _, first, inverse = np.unique(xy.view(np.dtype((np.void, 16))).ravel(), return_index=True, return_inverse=True)
    return xy[first], inverse.ravel()


def _discs(scenario: Scenario) -> tuple[list, list]:
    """The scenario's obstacles as horizontal discs (centre at t = 0, radius): those whose test depends on x, y
    only, as (cx, cy, r, the scenario's test of (x, y)), and the others as (cx, cy, r, z_lo, z_hi), the altitude
    band that they occupy."""
    xy_only: list = []
    z_bands: list = []
    for cell in scenario.weather:
        cx, cy = cell.center_at(0.0)
        if cell.top is None:
            xy_only.append((cx, cy, cell.core_radius, lambda x, y, c=cell: c.in_core(x, y, None, 0.0)))
        else:
            z_bands.append((cx, cy, cell.core_radius, -np.inf, cell.top))
    for zone in scenario.no_fly:
        cx, cy = zone.center
        if zone.floor == -np.inf and zone.top == np.inf:
            xy_only.append((cx, cy, zone.radius, lambda x, y, zn=zone: zn.contains(x, y)))
        else:
            z_bands.append((cx, cy, zone.radius, zone.floor, zone.top))
    for sphere in scenario.spheres:
        cx, cy, cz = sphere.center
        z_bands.append((cx, cy, sphere.radius, cz - sphere.radius, cz + sphere.radius))
    return xy_only, z_bands


def _disc_window(
    p: np.ndarray, q: np.ndarray, t: np.ndarray, cx: float, cy: float, radius: float
) -> tuple[np.ndarray, np.ndarray]:
    """Per line p -> q (horizontal), the inclusive range [lo, hi] of the samples ``t`` that can lie within
    ``radius`` of (cx, cy), one sample wider each side than the exact chord (lo > hi: none)."""
    ax, ay = p[:, 0] - cx, p[:, 1] - cy
    bx, by = q[:, 0] - p[:, 0], q[:, 1] - p[:, 1]
    bb = bx * bx + by * by
    t0 = np.divide(-(ax * bx + ay * by), bb, out=np.zeros(len(bb)), where=bb > 0)
    d2 = (ax + t0 * bx) ** 2 + (ay + t0 * by) ** 2
    half = np.sqrt(np.divide(np.maximum(radius * radius - d2, 0.0), bb, out=np.full(len(bb), np.inf), where=bb > 0))
    meets = (d2 <= radius * radius) & (t0 - half <= 1.0) & (t0 + half >= 0.0)
    lo = np.searchsorted(t, np.maximum(t0 - half, 0.0), side="left") - 1
    hi = np.searchsorted(t, np.minimum(t0 + half, 1.0), side="right")
    lo = np.where(meets, np.maximum(lo, 0), len(t))
    hi = np.where(meets, np.minimum(hi, len(t) - 1), -1)
    return lo, hi


def _window_samples(rows: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(row, sample) index pairs of the sample ranges lo[row]..hi[row] (inclusive) of the given rows."""
    n = hi[rows] - lo[rows] + 1
    ii = np.repeat(rows, n)
    starts = np.cumsum(n) - n
    ss = np.arange(int(n.sum())) - np.repeat(starts - lo[rows], n)
    return ii, ss


def _line_samples(
    p: np.ndarray, q: np.ndarray, t: np.ndarray, ii: np.ndarray, ss: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """x, y of sample ``t[ss]`` of line ``ii``: p + t (q - p), the same arithmetic as for a whole edge."""
    x = p[ii, 0] + t[ss] * (q[ii, 0] - p[ii, 0])
    y = p[ii, 1] + t[ss] * (q[ii, 1] - p[ii, 1])
    return x, y


def _filter(indptr: np.ndarray, target: np.ndarray, keep: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """CSR restricted to the edges where ``keep``."""
    src = np.repeat(np.arange(len(indptr) - 1), np.diff(indptr))
    counts = np.bincount(src[keep], minlength=len(indptr) - 1)
    return np.concatenate([[0], np.cumsum(counts)]).astype(np.int64), target[keep]


def build_layers(
    scenario: Scenario,
    n_layers: int,
    lateral_step_m: float,
    vertical_step_m: float,
    max_heading_offset_deg: float,
    margin_m: float = 0.5,
) -> LayerGraph:
    """The layer graph of a scenario (see the module docstring)."""
    lim = scenario.limits
    start, goal = scenario.start, scenario.goal
    d = goal[:2] - start[:2]
    dh = float(np.linalg.norm(d))
    axis = d / dh
    normal = np.array([-axis[1], axis[0]])
    z0 = scenario.terrain.min_height + lim.min_clearance_m
    zs = z0 + vertical_step_m * np.arange(max(1, math.floor((lim.ceiling_m - z0) / vertical_step_m + 1e-9) + 1))
    layers = [_make_layer(start[None, :].copy(), np.zeros(1, dtype=np.int64), 0.0)]
    for g in range(1, n_layers + 1):
        s = g * dh / (n_layers + 1)
        origin = start[:2] + s * axis
        k_lo, k_hi = _lateral_range(scenario, origin, normal, lateral_step_m)
        ks = np.arange(k_lo, k_hi + 1)
        kk, zz = np.meshgrid(ks, zs, indexing="ij")
        xy = origin + (kk.ravel() * lateral_step_m)[:, None] * normal
        pts = np.column_stack([xy, zz.ravel()])
        free = scenario.is_free(pts)
        layers.append(_make_layer(pts[free], kk.ravel()[free], s))
    layers.append(_make_layer(goal[None, :].copy(), np.zeros(1, dtype=np.int64), dh))
    ds_min = dh / (n_layers + 1)
    k_off = math.floor(ds_min * math.tan(math.radians(max_heading_offset_deg)) / lateral_step_m + 1e-9)
    raw = []
    for g in range(n_layers + 1):
        a, b = layers[g], layers[g + 1]
        if len(a.points) == 0 or len(b.points) == 0:
            raw.append((np.zeros(len(a.points) + 1, dtype=np.int64), np.zeros(0, dtype=np.int64)))
        else:
            raw.append(_edges(scenario, a, b, axis, normal, lateral_step_m, k_off, margin_m))
    costs: list[np.ndarray | None] = [None] * len(raw)
    wind_closed, unclosed = 0, list(raw)
    if in_air(scenario):
        unit, table = cost_unit(scenario), leg_table(scenario, 0.0)
        for g, (indptr, target) in enumerate(unclosed):
            cost, windy = _flown(scenario, layers[g], layers[g + 1], indptr, target, k_off, table)
            wind_closed += int(np.count_nonzero(windy))
            raw[g], costs[g] = _filter(indptr, target, ~windy), cost[~windy] / unit
    raw, viable, keeps = _prune(raw, layers)
    wind_blocked = bool(wind_closed and not viable[0][0] and _prune(unclosed, layers)[1][0][0])
    costs = [c if c is None else c[k] for c, k in zip(costs, keeps, strict=True)]
    layers = [Layer(lay.points, lay.k, v, lay.width, lay.s) for lay, v in zip(layers, viable, strict=True)]
    edges = [_edge_data(layers[g], layers[g + 1], *raw[g], axis, goal, costs[g]) for g in range(n_layers + 1)]
    turn_ok = _turn_lookahead(edges, lim.max_turn, math.radians(max_heading_offset_deg))
    edges = tuple(dataclasses.replace(e, turn_ok=ok) for e, ok in zip(edges, turn_ok, strict=True))
    for lay in layers:
        for arr in (lay.points, lay.k, lay.viable):
            arr.setflags(write=False)
    return LayerGraph(tuple(layers), edges, axis, normal, wind_closed, wind_blocked)


def _prune(
    raw: list[tuple[np.ndarray, np.ndarray]], layers: list[Layer]
) -> tuple[list[tuple[np.ndarray, np.ndarray]], list[np.ndarray], list[np.ndarray]]:
    """The backward pass: a node is viable when one of its edges reaches a viable node of the next layer. Returns
    the CSR edges between viable nodes, the viable mask of each layer and, per layer pair, the edges kept."""
    out = list(raw)
    viable = [np.zeros(len(layer.points), dtype=bool) for layer in layers]
    viable[-1][:] = True
    keeps: list[np.ndarray] = [np.zeros(0, dtype=bool)] * len(raw)
    for g in range(len(raw) - 1, -1, -1):
        indptr, target = raw[g]
        keeps[g] = viable[g + 1][target]
        out[g] = _filter(indptr, target, keeps[g])
        viable[g] = np.diff(out[g][0]) > 0
    return out, viable, keeps


def _flown(
    scenario: Scenario,
    a: Layer,
    b: Layer,
    indptr: np.ndarray,
    target: np.ndarray,
    k_off: int,
    table: tuple[np.ndarray, np.ndarray],
) -> tuple[np.ndarray, np.ndarray]:
    """Per edge a -> b: (the flight model's cost under the objective, True where it cannot be flown in the wind),
    as ``fly_legs`` flies them at t = 0, by its compiled leg (``_kernel.flown_edges``; ``table`` is
    ``planners.search.air.leg_table``). The threat at the targets is met at t = 0, or, where a threat field drifts
    and the objective counts the ISAA cost, at each edge's arrival (a second pass, once the durations are known)."""
    if len(target) == 0:
        return np.zeros(0), np.zeros(0, dtype=bool)
    air, wflat = table
    a_kmin = int(a.k.min())
    ground = _midpoint_ground(scenario, a, b, k_off) if scenario.wind_fields else np.zeros((1, 1))
    weights = np.asarray(scenario.weights, dtype=float)
    threat = bool(weights[2]) and scenario.has_threat
    wp = scenario.threat_at(a.points, 0.0) if threat else np.zeros(len(a.points))
    wq = scenario.threat_at(b.points, 0.0) if threat else np.zeros(len(b.points))
    args = (indptr, target, a.points, b.points, a.k, a_kmin, b.k, int(k_off), ground, wp)
    cost, duration, closed = kernel.flown_edges(*args, wq, False, weights, air, wflat)
    if threat and scenario.objective.mix_weights()[0] and threat_drifts(scenario):
        arrival = np.where(duration < np.inf, duration, 0.0)
        wq_edge = scenario.threat_at(b.points[target], arrival)
        cost = kernel.flown_edges(*args, wq_edge, True, weights, air, wflat)[0]
    return cost, closed


def _midpoint_ground(scenario: Scenario, a: Layer, b: Layer, k_off: int) -> np.ndarray:
    """(n_cols, 2 k_off + 1) terrain height (m) below the midpoint between a's column k = k_min + c and b's column
    k + o - k_off (the nodes of a column share their x, y bitwise); NaN where either column is empty."""
    a_kmin, a_colptr = _columns(a.k)
    b_kmin, b_colptr = _columns(b.k)
    cb = np.arange(len(a_colptr) - 1)[:, None] + (a_kmin - k_off - b_kmin) + np.arange(2 * k_off + 1)[None, :]
    ok = (cb >= 0) & (cb < len(b_colptr) - 1) & (np.diff(a_colptr) > 0)[:, None]
    ok[ok] = np.diff(b_colptr)[cb[ok]] > 0
    r, c = np.nonzero(ok)
    p, q = a.points[a_colptr[r], :2], b.points[b_colptr[cb[r, c]], :2]
    mid = p + 0.5 * (q - p)  # the midpoint of an edge, as fly_legs takes it
    out = np.full(cb.shape, np.nan)
    out[r, c] = scenario.terrain.height_at(mid[:, 0], mid[:, 1])
    return out


def _turn_lookahead(edges: list[Edges], max_turn: float, max_phi: float, bin_deg: float = 0.25) -> list[np.ndarray]:
    """Per layer pair, the edges after which the goal stays reachable within the turn limit (backward over the
    layers, headings binned at ``bin_deg``, conservatively; see ``planners.aco._kernel.turn_viability``)."""
    bin_w = math.radians(bin_deg)
    n_bins = math.ceil(2 * max_phi / bin_w) + 1
    allowed = np.ones((1, n_bins), dtype=bool)  # the goal: any arrival heading
    out: list[np.ndarray] = []
    for e in reversed(edges):
        ok, allowed = kernel.turn_viability(e.indptr, e.target, e.phi, allowed, -max_phi, bin_w, max_turn)
        out.append(ok)
    return out[::-1]


def _edge_data(
    a: Layer,
    b: Layer,
    indptr: np.ndarray,
    target: np.ndarray,
    axis: np.ndarray,
    goal: np.ndarray,
    cost: np.ndarray | None = None,
) -> Edges:
    """The Edges of a layer pair; ``cost`` per edge in the air (None: the length)."""
    src = np.repeat(np.arange(len(a.points)), np.diff(indptr))
    p, q = a.points[src], b.points[target]
    length = step_distance(p, q)
    d = q - p
    dh = np.ascontiguousarray(d[:, :2])
    along = dh @ axis
    lateral = dh @ np.array([-axis[1], axis[0]])
    phi = np.arctan2(lateral, along)
    to_goal = goal - b.points  # spatial_angle(p, q, goal), its target's part once per node
    theta = vector_angle(d, to_goal[target], length, np.linalg.norm(to_goal, axis=-1)[target])
    counts = np.diff(indptr)
    sums = np.bincount(src, weights=theta, minlength=len(a.points))
    theta_mean = np.divide(sums, counts, out=np.zeros(len(a.points)), where=counts > 0)
    arrays = (indptr, target, length, phi, theta, theta_mean, length if cost is None else cost)
    for arr in arrays:
        arr.setflags(write=False)
    return Edges(*arrays, turn_ok=np.ones(len(target), dtype=bool))


def goal_distance(layer: Layer, goal: np.ndarray) -> np.ndarray:
    """Q (eq. 5) of a layer's nodes: (n,) metres to the goal."""
    return target_distance(layer.points, goal)


def cached_layers(scenario: Scenario, *key: float) -> tuple[LayerGraph, bool]:
    """``build_layers(scenario, *key)``, built once per scenario and layout (cached on the scenario, freed with
    it); returns (graph, was_cached)."""
    hit = ("aco_layers", key) in scenario._cache
    graph = scenario.cached(("aco_layers", key), lambda: build_layers(scenario, *key))  # type: ignore[arg-type]
    return graph, hit
