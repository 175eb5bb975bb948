"""A posture plan along the tip's path: where the null space should be, made before the run.

The null-space objectives are local: between two spheres a link can sit at d_s from both,
their escape velocities balanced, while the tip's path pulls it on (the "stopped short"
deadlocks of the limits campaign). Postures that pass exist (the static IK check
finds them), but on the far side of the pinch. The plan finds a continuous chain of them:

    q*(s_0 = 0) = q0,   q*(s_k) = argmin Σ_j w_j (q_j − q*_j(s_{k−1}))²  with the tip at
    p(s_k), the joints in range, every (link, sphere) pair at least d_s + m_k apart,

k = 1..K along the line, the margin m_k the largest of the chain's margins that allows a
step of at most MAX_STEP_RAD on every joint (keeping the previous step's margin where a
larger one is not found let the chain hug the spheres and end in the pinch it is made to
avoid). Two chains are tried (CHAINS), then the posture graph:

* the quick one: margins of 10 mm down, and the metric w_j = (min_i v_i / v_j)² (v_j the
  URDF's joint speeds), so that a step's time, not its length, is what it spares. On the
  200-scene campaign, tried first, it halved the median delay (1.59 s against 3.08 s); it
  ends in more pinches;
* where it does, the clear one: margins of 40 mm down and w = 1;
* where that ends too, `plan_along_path` asks the posture graph
  (simulation/posture_graph.py).

A plan that still ends short (`complete` False) is not followed (simulation/diagram.py): the
run is the reactive one, its objective and the filter alone. A path of zero length (the tip
held) is a plan of q0 alone, which pulls nowhere.

Following it costs time where it reconfigures: the path speed is capped so that the plan's
joint rates stay within SPEED_FRACTION of the URDF's (control/objective/guide.py),
ṡ ≤ f v_j / |dq*_j/ds| on every segment (control/path_scaling.py brakes for the cap ahead
within the trapezoid's deceleration). The plan is made against static spheres; a person
moves, and is refused.
"""

from __future__ import annotations

import numpy as np

from lwa4_drake.control.objective.guide import PosturePlan
from lwa4_drake.simulation.posture_graph import graph_plan
from lwa4_drake.simulation.posture_search import PostureSearch
from lwa4_drake.simulation.scenario import Scenario

#: The chains tried, in order: the clearance margins above d_s (m) each asks for, most first,
#: and whether it weighs a joint's move by its speed. The quick chain keeps close to the
#: spheres, as the escape velocity does; where it ends in a pinch, the chain that keeps
#: away from them (up to 40 mm) passes more of them, at the price of the reconfigurations
#: its margins ask for.
CHAINS = (((0.01, 0.005, 0.0), True), ((0.04, 0.03, 0.02, 0.01, 0.005, 0.0), False))
#: Most a joint may move (rad) between two planned postures.
MAX_STEP_RAD = 0.3
#: Points along the line (the first is q0).
PLAN_POINTS = 81


def plan_postures(scenario: Scenario, tip0: np.ndarray, displacement: np.ndarray,
                  search: PostureSearch | None = None,
                  margins_m: tuple[float, ...] = CHAINS[0][0],
                  timed: bool = CHAINS[0][1]) -> PosturePlan:
    """The chain along the line from tip0 by `displacement` with the clearance margins
    `margins_m`, in the joints' time metric if `timed` (module docstring)."""
    search = search or PostureSearch(scenario)
    q = scenario.q0
    length = float(np.linalg.norm(displacement))
    arc, postures, margins = [0.0], [q], [search.margin(q)]
    complete = True
    weights = (search.joint_speeds.min() / search.joint_speeds) ** 2 if timed else None
    for s in np.linspace(0.0, length, PLAN_POINTS)[1:] if length > 0.0 else ():
        point = tip0 + (s / length) * displacement
        found = None
        for margin in margins_m:
            candidate = search.posture(point, q, search.clearance + margin, weights)
            if candidate is not None and np.abs(candidate - q).max() <= MAX_STEP_RAD:
                found = candidate
                break
        if found is None:
            complete = False
            break
        q = found
        arc.append(float(s))
        postures.append(q)
        margins.append(margin)
    return PosturePlan(np.array(arc), np.array(postures), np.array(margins), complete)


def plan_along_path(scenario: Scenario, tip0: np.ndarray, displacement: np.ndarray
                    ) -> PosturePlan:
    """The first of the CHAINS to reach the path's end, or where each stops before it, the
    quickest passage of the posture graph's GRAPH_SEEDS generators (simulation/
    posture_graph.py) where it finds one; else whichever plan reaches furthest."""
    search = PostureSearch(scenario)
    plans = []
    for margins_m, timed in CHAINS:
        plans.append(plan_postures(scenario, tip0, displacement, search, margins_m, timed))
        if plans[-1].complete:
            return plans[-1]
    graph = graph_plan(scenario, tip0, displacement, search, quickest=True).plan
    return graph if graph.complete else max([*plans, graph], key=lambda plan: plan.arc[-1])
