"""myopic: the default human planning only `horizon` (= 1) step ahead instead of T = 5 (paper: "plans forward
for one step").

Its one-step plan is no prediction over the planner's horizon, so its true model (oracle, idealized data)
is its own closed loop over that horizon: receding one-step best responses to the robot's plan as it
unfolds, each differentiable by the implicit gradient (closed_loop.RolloutModel).
"""

from __future__ import annotations

from hri_bench.humans.closed_loop import ClosedLoopHuman
from hri_bench.registry import register_human


@register_human("myopic")
class MyopicHuman(ClosedLoopHuman):
    """Best response over `human.horizon` steps (1 in conf/human/myopic.yaml) to the robot's plan; the
    machinery is ClosedLoopHuman's unchanged: only the horizon and the true model differ from the default."""
