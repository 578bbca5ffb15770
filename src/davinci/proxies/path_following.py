"""A proxy's plan following over ROS: ``/<robot>/plan`` (nav_msgs/Path) in, velocity commands to
the robot and ``/<robot>/plan_progress`` (davinci/PlanProgress) out.

The robot has no laser: its pose in the path's (map) frame is dead reckoning composed with
``initial_pose``, the map pose at which its odometry started. The proxy calls :meth:`update` with
each odometry pose and drives what it returns; :meth:`stop` ends following (bump, cliff, lost
link, an operator's cmd_vel). An empty Path cancels.
"""

from __future__ import annotations

import math
import threading
import time

import rospy
from geometry_msgs.msg import Pose2D
from nav_msgs.msg import Path

from davinci.msg import PlanProgress
from davinci.proxies.pure_pursuit import PurePursuit, PursuitSettings
from davinci.ros import convert

STATE_NAMES = {
    PlanProgress.IDLE: "idle",
    PlanProgress.FOLLOWING: "following",
    PlanProgress.REACHED: "reached",
    PlanProgress.STOPPED: "stopped",
}
COMMAND_PERIOD_S = 0.05
"""Velocity commands go to the robot at 20 Hz while following."""
PROGRESS_PERIOD_S = 0.2


def compose(base: tuple[float, float, float], pose: tuple[float, float, float]):
    """``pose`` (in the frame of ``base``) in the frame ``base`` is given in."""
    cos, sin = math.cos(base[2]), math.sin(base[2])
    return (
        base[0] + cos * pose[0] - sin * pose[1],
        base[1] + sin * pose[0] + cos * pose[1],
        math.remainder(base[2] + pose[2], math.tau),
    )


def initial_pose_param(value: str | list) -> tuple[float, float, float]:
    """``~initial_pose``: ``"x y yaw"`` (metres, radians) in the map frame."""
    items = value.replace(",", " ").split() if isinstance(value, str) else value
    try:
        numbers = tuple(float(item) for item in items)
    except (TypeError, ValueError):
        numbers = ()
    if len(numbers) != 3 or not all(math.isfinite(n) for n in numbers):
        raise ValueError(f"~initial_pose must be three numbers 'x y yaw', got {value!r}")
    return numbers


class PathFollowing:
    def __init__(
        self,
        robot: str,
        initial_pose: tuple[float, float, float],
        settings: PursuitSettings | None = None,
    ) -> None:
        self.robot = robot
        self.initial_pose = initial_pose
        self.settings = settings or PursuitSettings()
        self._lock = threading.Lock()
        self._pursuit: PurePursuit | None = None
        self._frame = "map"
        self._last_command = 0.0
        self._last_progress = 0.0
        self._progress_pub = rospy.Publisher(
            convert.topic(robot, "plan_progress"), PlanProgress, queue_size=10, latch=True
        )
        rospy.Subscriber(convert.topic(robot, "plan"), Path, self._on_plan, queue_size=1)

    @property
    def active(self) -> bool:
        return self._pursuit is not None

    def _on_plan(self, path: Path) -> None:
        points = [(p.pose.position.x, p.pose.position.y) for p in path.poses]
        with self._lock:
            if not points:
                self._end(PlanProgress.STOPPED, "an empty plan: following cancelled")
                return
            self._pursuit = PurePursuit(points, self.settings)
            self._frame = path.header.frame_id or "map"
            self._last_command = 0.0
        rospy.loginfo(
            f"{self.robot}: following a plan of {len(points)} poses, "
            f"{self._pursuit.length:.2f} m in frame {self._frame}"
        )

    def update(self, odom_pose: tuple[float, float, float]) -> tuple[float, float] | None:
        """The (linear, angular) command to send now, or None (idle, or not yet time)."""
        pose = compose(self.initial_pose, odom_pose)
        with self._lock:
            pursuit = self._pursuit
            if pursuit is None:
                return None
            steering = pursuit.steer(pose)
            now = time.monotonic()
            if steering.reached:
                self._end(PlanProgress.REACHED, "goal reached", pose, pursuit)
                return 0.0, 0.0
            if now - self._last_progress >= PROGRESS_PERIOD_S:
                self._last_progress = now
                self._publish(PlanProgress.FOLLOWING, "following", pose, pursuit, steering.progress)
            if now - self._last_command < COMMAND_PERIOD_S:
                return None
            self._last_command = now
            return steering.linear, steering.angular

    def stop(self, reason: str, odom_pose: tuple[float, float, float] | None = None) -> bool:
        """Stop following (if it was) and say why; True if it was following."""
        with self._lock:
            if self._pursuit is None:
                return False
            pose = compose(self.initial_pose, odom_pose) if odom_pose else None
            self._end(PlanProgress.STOPPED, reason, pose, self._pursuit)
        rospy.logwarn(f"{self.robot}: plan following stopped: {reason}")
        return True

    def _end(self, state: int, message: str, pose=None, pursuit: PurePursuit | None = None):
        self._pursuit = None
        progress = 1.0 if state == PlanProgress.REACHED else 0.0
        if pursuit is not None and pose is not None and state != PlanProgress.REACHED:
            progress = pursuit.steer(pose).progress
        self._publish(state, message, pose, pursuit, progress)

    def _publish(self, state: int, message: str, pose, pursuit, progress: float) -> None:
        report = PlanProgress(state=state, state_name=STATE_NAMES[state], message=message)
        report.header.stamp = rospy.Time.now()
        report.header.frame_id = self._frame
        report.progress = progress
        if pose is not None and pursuit is not None:
            report.pose = Pose2D(*pose)
            report.distance_to_goal = math.hypot(*(pursuit.goal - pose[:2]))
            report.distance_remaining = max(0.0, (1.0 - progress) * pursuit.length)
        self._progress_pub.publish(report)
