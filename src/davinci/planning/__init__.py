"""Global path planning on occupancy grids (no ROS, no Hadoop): inflated costmap, grid search,
goal snapping and path smoothing; davinci.server.planning serves it, davinci.proxies follow it."""

from davinci.planning.costmap import Costmap, inflate
from davinci.planning.planner import Plan, PlanningError, make_plan

__all__ = ["Costmap", "Plan", "PlanningError", "inflate", "make_plan"]
