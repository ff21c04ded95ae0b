"""The coverage maps MotionOptimizer shares in coverage search mode (motion_optimizer/coverage, CoverageSummary).

Each drone publishes its merged map at `coverage/summary_rate` and keeps the last good summary of every other drone;
the control tick merges them into its own map, adopts the highest plan epoch and takes the sender's anchor (where it
was when it adopted its plan: the parts go to the drones by their anchors, control.coverage_search). A summary of
another cell size, with a malformed box or with an anchor that is not finite or lies far outside the safety area
(the input bounds) is dropped with a throttled warning naming the field.
"""

import threading

import rospy

from perception_formation.control.coverage_map import CoverageSummary as Summary
from perception_formation.msg import CoverageSummary
from perception_formation.nodelets import periodic

#: A summary larger than this many base.ITEM_BYTES (256 bytes: 2 048 cells each) is dropped unread.
MAX_SUMMARY_ITEMS = 256


class CoverageSharing:
    """Publisher of the own coverage map and the others' last summaries (one lock of its own)."""

    def __init__(self, component, coverage, rate):
        self.component = component
        self.coverage = coverage
        self.lock = threading.Lock()
        self._pending = {}  # name -> (Summary, epoch, (plan key, x, y) or None)
        self.publisher = rospy.Publisher(component.private("coverage"), CoverageSummary, queue_size=1)
        self.subscribers = component.subscribe_to_others(
            "motion_optimizer/coverage", CoverageSummary, self.on_summary, max_items=MAX_SUMMARY_ITEMS
        )
        self.timer = periodic.every(1.0 / rate, component.guarded(self._on_timer, "the coverage timer"))

    def on_summary(self, msg, name):
        topic = "/%s/motion_optimizer/coverage" % name
        if msg.uav_name and msg.uav_name != name:
            self.component.drop(topic, "uav_name %r is not %s" % (msg.uav_name, name))
            return
        summary = Summary(msg.cell_size, msg.origin_i, msg.origin_j, msg.size_i, msg.size_j, msg.seen)
        problem = summary.problem()
        if not problem and abs(summary.cell - self.coverage.cell) > 1e-9:
            problem = "cell_size %g is not the own %g" % (summary.cell, self.coverage.cell)
        if not problem and msg.anchored:
            problem = self.component.bounds.problem_of_xy((msg.anchor_x, msg.anchor_y), "anchor")
        if problem:
            self.component.drop(topic, problem)
            return
        with self.lock:
            anchor = (msg.anchor_plan, msg.anchor_x, msg.anchor_y) if msg.anchored else None
            self._pending[name] = (summary, msg.epoch, anchor)

    def apply(self):
        """Merge the summaries received since the last call (under the component's lock, in the control tick)."""
        with self.lock:
            pending, self._pending = self._pending, {}
        for name, (summary, epoch, anchor) in pending.items():
            self.coverage.merge(summary)
            self.coverage.adopt_epoch(epoch)
            if anchor is not None:
                self.coverage.set_anchor(name, anchor[0], anchor[1:])

    def message(self):
        """The own CoverageSummary (under the component's lock); None before the region is known."""
        cov = self.coverage
        if cov.map is None:
            return None
        s = cov.map.summary()
        msg = CoverageSummary()
        msg.header.stamp = rospy.Time.now()
        msg.header.frame_id = self.component.world_frame
        msg.uav_name = self.component.uav_name
        msg.epoch = cov.epoch
        msg.team = list(cov.names)
        msg.cell_size = s.cell
        msg.origin_i, msg.origin_j, msg.size_i, msg.size_j = s.i0, s.j0, s.nx, s.ny
        msg.seen = s.bits
        msg.coverage_fraction = cov.fraction
        msg.region_area = cov.region.area_m2
        msg.complete = cov.complete
        anchor = cov.anchor
        msg.anchored = anchor is not None
        if anchor is not None:
            msg.anchor_plan, (msg.anchor_x, msg.anchor_y) = anchor
        return msg

    def _on_timer(self, _event):
        if not self.component.is_initialized:
            return
        with self.component.lock:
            msg = self.message()
        if msg is not None:
            self.publisher.publish(msg)

    def shutdown(self):
        self.timer.shutdown()
