"""A posture graph along the tip's path: many postures at each point, joined where the joint
motion between them keeps the clearance, searched by dynamic programming.

The greedy chain (one posture per point, each the nearest to the last) stops at the pinch it
walks into: the self-motion manifold of the position task (7 − 3 = 4 dimensions on the LWA4)
can split into pieces, and the nearest posture lies on the piece that ends. Cartesian-path
planners for redundant arms build a layered graph instead (ROS-Industrial's Descartes,
SPEC §15):

* **Layers.** At K + 1 points p(s_k) of the line, s_k = k L / K, postures with the tip at
  the point, the joints in range and every (link, sphere) pair at least d_s + NODE_MARGIN_M
  apart (simulation/posture_search.py, SLSQP). The layers grow twice. Forward from q0: each
  node of layer k − 1 seeds layer k as it is (the nearest posture, the greedy chain's) and
  displaced by SPREAD_RAD along a random direction of the tip Jacobian's null space (another
  posture of the same self-motion); where that leaves fewer than NODES_PER_LAYER, RANDOM_SEEDS
  uniform postures seed it too. A posture is kept only with a clear edge (below) from the
  layer before, within DUPLICATE_RAD of no kept one, at most NODES_PER_LAYER a layer, the
  clearest. Backward, the same from END_SEEDS uniform postures at the path's end. Each grows
  until a layer keeps none.
* **Edges.** Node a of layer k − 1 joins node b of layer k where no joint moves more than
  MAX_STEP_RAD and the straight joint motion a → b keeps every pair at d_s: checked at
  postures EDGE_RESOLUTION_RAD apart on the joint that moves most (the step's ends and
  ⌈max |Δq| / resolution⌉ − 1 postures between them), the joint range holding on the segment
  because it holds at its ends.
* **Cost and search.** An edge costs the time it takes within the joint speeds and the path's
  own speed: max(Δs / v_path, max_j |Δq_j| / (f v_j)), f = SPEED_FRACTION (the cap the guide
  then puts on the path speed, control/objective/guide.py). Dynamic programming over the
  layers of both growths gives each node its least time from q0 (and from the path's end),
  an edge checked only where it would lower a cost; the plan is the cheapest chain to the end.
* **A self-motion where the two do not meet.** The piece of the self-motion manifold q0 lies
  on can end before the path does while the end's piece reaches back past it (the trees lie
  2-3 rad apart there). Then, at the earliest layer holding both, the arm reconfigures with
  the tip held: a walk of postures WALK_STEP_RAD apart towards one of the end's nodes, each
  joined to the last by a clear edge (`walk`). In the plan its postures share their layer's
  point, spread over a small part of the next step's arc length, so that the guide's rates
  stay finite; the speed cap then holds the path while the joints reconfigure.

A chain found is a proof of a passage at the stated resolution (every node and every checked
posture of every edge keeps d_s). No chain is evidence of a block, with the layer where the
graph ended and the postures it tried reported (`GraphSearch`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from lwa4_drake.control.objective.guide import SPEED_FRACTION, PosturePlan
from lwa4_drake.simulation.posture_search import PostureSearch
from lwa4_drake.simulation.scenario import Scenario

#: Layers after q0's (points along the line).
LAYERS = 40
#: Most postures a layer keeps.
NODES_PER_LAYER = 6
#: The clearance above d_s (m) a node is asked to keep (its edges are checked at d_s).
NODE_MARGIN_M = 0.01
#: Most a joint may move (rad) along one edge.
MAX_STEP_RAD = 0.3
#: Most a joint moves (rad) between two checked postures of an edge.
EDGE_RESOLUTION_RAD = 0.05
#: The null-space displacement (rad) of a node's second seed.
SPREAD_RAD = 0.2
#: Two postures closer than this on every joint (rad) are one node.
DUPLICATE_RAD = 0.05
#: Uniform seeds of a layer that kept fewer than NODES_PER_LAYER nodes.
RANDOM_SEEDS = 4
#: A self-motion's step (rad) and most steps, where the graph grown from q0 and the one
#: grown from the path's end do not meet.
WALK_STEP_RAD = 0.2
MAX_WALK_STEPS = 40
#: Pairs of nodes a layer tries to join by a self-motion.
WALK_ATTEMPTS = 2
#: Uniform seeds of the last layer, from which the graph also grows backwards.
END_SEEDS = 12
#: Random generators tried before the graph reports no passage.
GRAPH_SEEDS = 3


def _duplicate(q: np.ndarray, kept) -> bool:
    """q within DUPLICATE_RAD of one of `kept` on every joint."""
    return any(np.abs(q - other).max() < DUPLICATE_RAD for other in kept)


@dataclass(frozen=True)
class GraphSearch:
    """What the graph found: the plan (complete when a chain reaches the path's end), the
    layer where it ended (the last reached; LAYERS when complete), the plan's time within
    the speeds (s, the edges' times summed), the steps of its self-motion (0: none), the
    seeds tried, and what it solved and checked."""

    plan: PosturePlan
    last_layer: int
    layers: int
    time: float
    walk_steps: int
    seeds: int
    postures_solved: int
    nodes: int
    edges_checked: int

    @property
    def passage(self) -> bool:
        """A chain of checked postures and edges reaches the path's end."""
        return self.plan.complete

    def summary(self) -> str:
        """One line: the verdict's evidence."""
        return (f"{self.last_layer}/{self.layers} layers, plan {self.time:.1f} s, "
                f"{self.nodes} postures kept of {self.postures_solved} solved, "
                f"{self.edges_checked} edges checked, seeds {self.seeds}")


class PostureGraph:
    """The graph of the scenario's arm among its spheres, grown from the random generator of
    `seed` with at most `nodes_per_layer` postures a layer and `random_seeds` uniform seeds
    of a short layer (module docstring: NODES_PER_LAYER and RANDOM_SEEDS, the defaults);
    `search_path` builds it along one line."""

    def __init__(self, scenario: Scenario, search: PostureSearch | None = None,
                 seed: int = 0, nodes_per_layer: int = NODES_PER_LAYER,
                 random_seeds: int = RANDOM_SEEDS) -> None:
        self.scenario = scenario
        self.nodes_per_layer, self.random_seeds = nodes_per_layer, random_seeds
        self.search = search or PostureSearch(scenario)
        self.rng = np.random.default_rng(seed)
        self.path_speed = scenario.trajectory.peak_speed
        self.joint_speeds = self.search.joint_speeds
        self.edges_checked = 0
        self.postures_solved = 0

    def edge_postures(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """The postures of the straight motion a → b that an edge check visits (ends
        included), EDGE_RESOLUTION_RAD apart on the joint that moves most."""
        steps = max(1, math.ceil(np.abs(b - a).max() / EDGE_RESOLUTION_RAD))
        return a + np.linspace(0.0, 1.0, steps + 1)[:, None] * (b - a)

    def edge_clear(self, a: np.ndarray, b: np.ndarray) -> bool:
        """The motion a → b moves no joint more than MAX_STEP_RAD and keeps d_s at every
        posture edge_postures visits (the ends are nodes: checked already)."""
        if np.abs(b - a).max() > MAX_STEP_RAD:
            return False
        self.edges_checked += 1
        return all(self.search.margin(q) >= 0.0 for q in self.edge_postures(a, b)[1:-1])

    def edge_time(self, a: np.ndarray, b: np.ndarray, arc_step: float) -> float:
        """The edge's time (s) within the path's speed and SPEED_FRACTION of the joints'."""
        joint_time = float((np.abs(b - a) / (SPEED_FRACTION * self.joint_speeds)).max())
        return max(arc_step / self.path_speed, joint_time)

    def _seeds(self, q: np.ndarray) -> list[np.ndarray]:
        """q itself and q displaced by SPREAD_RAD along a random null-space direction."""
        J = self.search.tip_jacobian(q)
        null = np.linalg.svd(J)[2][J.shape[0]:]  # rows: an orthonormal null-space basis
        direction = self.rng.standard_normal(null.shape[0]) @ null
        return [q, q + SPREAD_RAD * direction / np.linalg.norm(direction)]

    def _solve(self, point: np.ndarray, seed: np.ndarray) -> np.ndarray | None:
        search = self.search
        return search.posture(point, np.clip(seed, search.seed_lower, search.seed_upper),
                              search.clearance + NODE_MARGIN_M)

    def _grow(self, points: np.ndarray, first: list[np.ndarray]) -> list[list[np.ndarray]]:
        """Nodes at `points` (the first layer `first`), each joined to the layer before by a
        clear edge: seeded by that layer's nodes (as they are and spread) and, where that
        leaves it short, by `random_seeds` uniform postures; at most `nodes_per_layer` a
        layer, the clearest. Ends at the first layer with none, padded with empty layers."""
        layers = [first]
        for point in points[1:]:
            found: list[tuple[float, np.ndarray]] = []

            def add(q: np.ndarray | None) -> None:
                if q is None or _duplicate(q, (kept for _, kept in found)):
                    return
                if any(self.edge_clear(p, q) for p in layers[-1]):
                    found.append((self.search.margin(q), q))

            for p in layers[-1]:
                for seed in self._seeds(p):
                    self.postures_solved += 1
                    add(self._solve(point, seed))
            for _ in range(self.random_seeds if len(found) < self.nodes_per_layer else 0):
                self.postures_solved += 1
                add(self._solve(point, self.search.random_posture(self.rng)))
            if not found:
                break
            found.sort(key=lambda node: -node[0])
            layers.append([q for _, q in found[:self.nodes_per_layer]])
        return layers + [[] for _ in range(len(points) - len(layers))]

    def walk(self, point: np.ndarray, start: np.ndarray, goal: np.ndarray
             ) -> list[np.ndarray] | None:
        """A self-motion at `point` from `start` towards `goal`: postures WALK_STEP_RAD
        apart (each the nearest to a seed that far along the straight way to the goal),
        each joined to the last by a clear edge, until one joins the goal by a clear edge;
        None where it stalls or takes more than MAX_WALK_STEPS."""
        postures, q = [], start
        for _ in range(MAX_WALK_STEPS):
            if self.edge_clear(q, goal):
                return postures
            toward = goal - q
            seed = q + toward * min(1.0, WALK_STEP_RAD / np.abs(toward).max())
            self.postures_solved += 1
            found = self._solve(point, seed)
            if found is None or np.abs(found - q).max() < DUPLICATE_RAD \
                    or not self.edge_clear(q, found):
                return None
            postures.append(found)
            q = found
        return None

    def _costs(self, layers: list[list[np.ndarray]], arc_step: float, sources: int
               ) -> tuple[list[np.ndarray], list[np.ndarray]]:
        """Dynamic programming from layers[0]'s first `sources` nodes: each node's least time
        and its predecessor, an edge checked only where it would lower a node's cost."""
        costs = [np.where(np.arange(len(layers[0])) < sources, 0.0, np.inf)]
        parents = [np.full(len(layers[0]), -1)]
        for k in range(1, len(layers)):
            cost, parent = np.full(len(layers[k]), np.inf), np.full(len(layers[k]), -1)
            for i, q in enumerate(layers[k]):
                for j in np.argsort(costs[-1]):
                    if not np.isfinite(costs[-1][j]):
                        break
                    a = layers[k - 1][j]
                    total = costs[-1][j] + self.edge_time(a, q, arc_step)
                    if total < cost[i] and self.edge_clear(a, q):
                        cost[i], parent[i] = total, j
            costs.append(cost)
            parents.append(parent)
        return costs, parents

    @staticmethod
    def _chain(layers, parents, k: int, j: int) -> list[tuple[int, np.ndarray]]:
        """[(layer, posture)] from layer 0 to node j of layer k (forward parents)."""
        chain = []
        for layer in range(k, -1, -1):
            chain.append((layer, layers[layer][j]))
            j = parents[layer][j]
        return chain[::-1]

    def _joined(self, points, layers, forward_costs, forward_parents, backward_costs,
                backward_parents) -> list[tuple[int, np.ndarray]] | None:
        """Where q0's nodes and the end's do not meet: at each layer holding both, the
        earliest first (the farthest from the pinch), a self-motion from one of q0's to one
        of the end's, the nearest WALK_ATTEMPTS pairs; the whole chain, or None."""
        for k in range(LAYERS + 1):
            pairs = sorted((np.abs(layers[k][a] - layers[k][b]).max(), a, b)
                           for a in np.flatnonzero(np.isfinite(forward_costs[k]))
                           for b in np.flatnonzero(np.isfinite(backward_costs[k])))
            for _, a, b in pairs[:WALK_ATTEMPTS]:
                walk = self.walk(points[k], layers[k][a], layers[k][b])
                if walk is None:
                    continue
                head = self._chain(layers, forward_parents, k, a)
                tail, j = [], b
                for layer in range(k, LAYERS + 1):
                    tail.append((layer, layers[layer][j]))
                    j = backward_parents[layer][j]
                return head + [(k, q) for q in walk] + tail
        return None

    def search_path(self, tip0: np.ndarray, displacement: np.ndarray) -> GraphSearch:
        """Build the graph and return its cheapest chain (module docstring)."""
        q0 = self.scenario.q0
        length = float(np.linalg.norm(displacement))
        if length == 0.0:
            plan = PosturePlan(np.zeros(1), q0[None, :], np.array([self.search.margin(q0)]),
                               True)
            return GraphSearch(plan, 0, 0, 0.0, 0, 1, 0, 1, 0)
        arc = np.linspace(0.0, length, LAYERS + 1)
        points = tip0 + (arc / length)[:, None] * displacement
        forward = self._grow(points, [q0])
        ends = [q for q in (self._solve(points[-1], self.search.random_posture(self.rng))
                            for _ in range(END_SEEDS)) if q is not None]
        self.postures_solved += END_SEEDS
        backward = self._grow(points[::-1], ends)[::-1]
        layers = [f + [q for q in b if not _duplicate(q, f)]
                  for f, b in zip(forward, backward, strict=True)]
        arc_step = arc[1] - arc[0]
        forward_costs, forward_parents = self._costs(layers, arc_step, 1)  # from q0
        backward_costs, backward_parents = self._costs(layers[::-1], arc_step,
                                                       len(layers[-1]))
        backward_costs, backward_parents = backward_costs[::-1], backward_parents[::-1]
        if np.isfinite(forward_costs[-1]).any():
            chain = self._chain(layers, forward_parents, LAYERS,
                                int(np.argmin(forward_costs[-1])))
        else:
            chain = self._joined(points, layers, forward_costs, forward_parents,
                                 backward_costs, backward_parents)
        if chain is None:  # the cheapest chain to the last layer reached
            last = max(k for k in range(LAYERS + 1) if np.isfinite(forward_costs[k]).any())
            chain = self._chain(layers, forward_parents, last,
                                int(np.argmin(forward_costs[last])))
        postures = np.array([q for _, q in chain])
        arc_of = np.array([arc[k] for k, _ in chain])
        held = np.flatnonzero(np.diff([k for k, _ in chain]) == 0)  # a self-motion's steps
        if held.size:  # spread over half the next step's arc, each step by its time
            times = np.array([self.edge_time(postures[i], postures[i + 1], 0.0) for i in held])
            arc_of[held[0] + 1:held[-1] + 2] += 0.5 * arc_step * np.cumsum(times) / times.sum()
        plan_time = sum(self.edge_time(postures[i], postures[i + 1], arc_of[i + 1] - arc_of[i])
                        for i in range(len(chain) - 1))
        last = chain[-1][0]
        margins = np.array([self.search.margin(q0)] + [NODE_MARGIN_M] * (len(chain) - 1))
        plan = PosturePlan(arc_of, postures, margins, last == LAYERS)
        return GraphSearch(plan, last, LAYERS, float(plan_time), int(held.size), 1,
                           self.postures_solved, sum(len(layer) for layer in layers),
                           self.edges_checked)


def graph_plan(scenario: Scenario, tip0: np.ndarray, displacement: np.ndarray,
               search: PostureSearch | None = None, seeds: int = GRAPH_SEEDS,
               nodes_per_layer: int = NODES_PER_LAYER, random_seeds: int = RANDOM_SEEDS,
               quickest: bool = False) -> GraphSearch:
    """The graph along the line from tip0 by `displacement`, grown from seeds 0, 1, ... until
    one finds a passage (at most `seeds`), each with `nodes_per_layer` and `random_seeds`
    (PostureGraph); with `quickest`, from all `seeds`, keeping the passage of least time (a
    planner's: the generators' chains can differ by seconds). Else the one that reached
    furthest. `seeds` in the result counts those tried."""
    search = search or PostureSearch(scenario)
    best = None
    for seed in range(seeds):
        found = PostureGraph(scenario, search, seed, nodes_per_layer, random_seeds
                             ).search_path(tip0, displacement)
        if best is None or _better(found, best):
            best = found
        if found.passage and not quickest:
            break
    return dataclasses.replace(best, seeds=seed + 1)


def _better(found: GraphSearch, best: GraphSearch) -> bool:
    """A passage over none, the quicker of two passages, the furthest of two ends."""
    if found.passage != best.passage:
        return found.passage
    return found.time < best.time if found.passage else found.last_layer > best.last_layer
