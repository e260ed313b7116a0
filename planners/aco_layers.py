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
sampled twice). Weather cores, no-fly zones and spheres, when the scenario has any, are tested by
``Scenario.violation_codes`` on the samples of the edges that passed. Nodes from which no chain of edges reaches
the goal are pruned (backward pass), and a second backward pass over binned headings (the turn lookahead) marks
the edges after which the goal stays reachable within the turn limit. The planner re-checks every new best path
with ``Scenario.first_violation`` and bans, for the rest of that plan, any leg the scenario rejects.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from planners import _aco_kernel as kernel
from planners.aco_heuristic import spatial_angle, step_distance, target_distance
from uav_env.scenario import Scenario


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
    angle at the target, rad), ``turn_ok`` (an ant arriving by this edge can still reach the goal within the turn
    limit: the turn lookahead) and ``theta_mean`` per source (mean theta over its edges, rad)."""

    indptr: np.ndarray
    target: np.ndarray
    length: np.ndarray
    phi: np.ndarray
    theta: np.ndarray
    theta_mean: np.ndarray
    turn_ok: np.ndarray


@dataclass(frozen=True, eq=False)
class LayerGraph:
    """Layers 0..f+1 (start, the f planes, goal) and the edges between consecutive layers."""

    layers: tuple[Layer, ...]
    edges: tuple[Edges, ...]
    axis: np.ndarray
    normal: np.ndarray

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
    xy = pa[:, :, None, :] + t[None, None, :, None] * (pb - pa)[:, :, None, :]  # (n_cols, n_o, nt, 2)
    xy[..., 0] = np.clip(xy[..., 0], 0.0, scenario.terrain.extent[0])
    xy[..., 1] = np.clip(xy[..., 1], 0.0, scenario.terrain.extent[1])
    ground = scenario.terrain.height_at(xy[..., 0], xy[..., 1])
    b_kmin, b_colptr = _columns(b.k)
    indptr, target = kernel.clear_edges(
        a_col.astype(np.int64), a.k.astype(np.int64), a.points[:, 2].copy(), np.ascontiguousarray(ground), t,
        b_kmin, b_colptr, b.points[:, 2].copy(), float(ds), float(lateral_step), int(k_off),
        lim.min_clearance_m + margin_m, math.tan(lim.max_climb), math.tan(lim.max_dive),
    )  # fmt: skip
    if scenario.weather or scenario.spheres or scenario.no_fly:
        indptr, target = _obstacle_filter(scenario, a, b, indptr, target, t)
    return indptr, target


def _obstacle_filter(
    scenario: Scenario, a: Layer, b: Layer, indptr: np.ndarray, target: np.ndarray, t: np.ndarray, chunk: int = 20_000
) -> tuple[np.ndarray, np.ndarray]:
    """Drop the edges whose samples meet a weather core, no-fly zone or sphere (the terrain is already checked:
    the scenario's own test runs with the ground at -inf)."""
    src = np.repeat(np.arange(len(a.points)), np.diff(indptr))
    keep = np.ones(len(target), dtype=bool)
    for lo in range(0, len(target), chunk):
        p = a.points[src[lo : lo + chunk]]
        q = b.points[target[lo : lo + chunk]]
        pts = p[:, None, :] + t[None, :, None] * (q - p)[:, None, :]
        codes = scenario.violation_codes(pts[..., 0], pts[..., 1], pts[..., 2], ground=np.full(pts.shape[:2], -np.inf))
        keep[lo : lo + chunk] = ~np.any(codes != 0, axis=1)
    return _filter(indptr, target, keep)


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
    # Backward pass: a node is viable when one of its edges reaches a viable node of the next layer.
    viable = [np.zeros(len(layer.points), dtype=bool) for layer in layers]
    viable[-1][:] = True
    for g in range(n_layers, -1, -1):
        indptr, target = raw[g]
        keep = viable[g + 1][target]
        indptr, target = _filter(indptr, target, keep)
        raw[g] = (indptr, target)
        viable[g] = np.diff(indptr) > 0
    layers = [Layer(lay.points, lay.k, v, lay.width, lay.s) for lay, v in zip(layers, viable, strict=True)]
    edges = [_edge_data(layers[g], layers[g + 1], *raw[g], axis, goal) for g in range(n_layers + 1)]
    turn_ok = _turn_lookahead(edges, lim.max_turn, math.radians(max_heading_offset_deg))
    edges = tuple(dataclasses.replace(e, turn_ok=ok) for e, ok in zip(edges, turn_ok, strict=True))
    for lay in layers:
        for arr in (lay.points, lay.k, lay.viable):
            arr.setflags(write=False)
    return LayerGraph(tuple(layers), edges, axis, normal)


def _turn_lookahead(edges: list[Edges], max_turn: float, max_phi: float, bin_deg: float = 0.25) -> list[np.ndarray]:
    """Per layer pair, the edges after which the goal stays reachable within the turn limit (backward over the
    layers, headings binned at ``bin_deg``, conservatively; see ``_aco_kernel.turn_viability``)."""
    bin_w = math.radians(bin_deg)
    n_bins = math.ceil(2 * max_phi / bin_w) + 1
    allowed = np.ones((1, n_bins), dtype=bool)  # the goal: any arrival heading
    out: list[np.ndarray] = []
    for e in reversed(edges):
        ok, allowed = kernel.turn_viability(e.indptr, e.target, e.phi, allowed, -max_phi, bin_w, max_turn)
        out.append(ok)
    return out[::-1]


def _edge_data(a: Layer, b: Layer, indptr: np.ndarray, target: np.ndarray, axis: np.ndarray, goal: np.ndarray) -> Edges:
    src = np.repeat(np.arange(len(a.points)), np.diff(indptr))
    p, q = a.points[src], b.points[target]
    length = step_distance(p, q)
    along = (q[:, :2] - p[:, :2]) @ axis
    lateral = (q[:, :2] - p[:, :2]) @ np.array([-axis[1], axis[0]])
    phi = np.arctan2(lateral, along)
    theta = spatial_angle(p, q, goal)
    counts = np.diff(indptr)
    sums = np.bincount(src, weights=theta, minlength=len(a.points))
    theta_mean = np.divide(sums, counts, out=np.zeros(len(a.points)), where=counts > 0)
    arrays = (indptr, target, length, phi, theta, theta_mean)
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
