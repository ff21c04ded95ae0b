"""Lockstep of the simulated cameras with the drones' perception, for a free-running simulated clock.

With `real_time_factor` 0 the stub simulator advances as fast as it can; without a brake it would outrun the
drones, whose perception would then drop most frames and see a different mission. In lockstep a drone's next
frame waits until the drone has answered its previous one (a message on `/<uav>/<topic>` stamped at or after the
frame) or until a wall-clock timeout, so the clock runs exactly as fast as the slowest drone's perception allows.
"""

import threading

import rospy

from perception_formation.msg import DetectionArray


class CameraLockstep:
    """Per-drone stamps of the last frame sent and of the newest answer."""

    def __init__(self, uav_names, topic, timeout):
        self.timeout = float(timeout)
        self.timeouts = 0
        self._cond = threading.Condition()
        self._sent = {name: None for name in uav_names}
        self._answered = {name: float("-inf") for name in uav_names}
        self._subscribers = [
            rospy.Subscriber(
                "/%s/%s" % (name, topic.lstrip("/")), DetectionArray, self._on_answer, callback_args=name, queue_size=5
            )
            for name in uav_names
        ]

    def _on_answer(self, msg, name):
        stamp = msg.header.stamp.to_sec()
        with self._cond:
            if stamp > self._answered[name]:
                self._answered[name] = stamp
                self._cond.notify_all()

    def frame_sent(self, name, stamp):
        with self._cond:
            self._sent[name] = stamp

    def wait(self, name):
        """Block until `name` has answered its last frame or the timeout passed (counted in `timeouts`)."""
        with self._cond:
            sent = self._sent[name]
            if sent is None:
                return True
            done = self._cond.wait_for(lambda: self._answered[name] >= sent - 1e-6, self.timeout)
            if not done:
                self.timeouts += 1
            return done

    def shutdown(self):
        for sub in self._subscribers:
            sub.unregister()
