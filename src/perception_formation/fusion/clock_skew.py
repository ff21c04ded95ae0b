"""Neighbours whose clocks run ahead of this drone's, judged from the stamps of what they send.

SensFuse judges freshness by header stamps, so a neighbour whose clock runs ahead sends estimates that look newer
than they are (and beyond `input/max_future` they are dropped outright). A message stamped with the time of its
newest measurement can only be older than its arrival when both clocks agree; a stamp ahead of the local clock by
more than `tolerance` means the sender's clock is ahead. The newest lead of each neighbour is kept; `ahead()` lists
those whose last message led by more than the tolerance. No ROS here.
"""


class ClockSkew:
    """The lead (stamp - local clock at arrival) of each neighbour's newest message."""

    def __init__(self, tolerance):
        if not tolerance >= 0.0:
            raise ValueError("clock skew tolerance must be >= 0 s, got %r" % (tolerance,))
        self.tolerance = float(tolerance)
        self.lead = {}

    def observe(self, neighbour, stamp, now):
        """Record a message of `neighbour` stamped `stamp` arriving at local time `now`; True when it is ahead."""
        lead = float(stamp) - float(now)
        self.lead[neighbour] = lead
        return lead > self.tolerance

    def ahead(self):
        """{neighbour: lead [s]} of the neighbours whose newest message was ahead of the local clock."""
        return {n: lead for n, lead in sorted(self.lead.items()) if lead > self.tolerance}

    def describe(self):
        """'' when every clock agrees, else e.g. 'uav3 0.80 s ahead of this clock (synchronise with chrony)'."""
        ahead = self.ahead()
        if not ahead:
            return ""
        return "%s ahead of this clock (synchronise the clocks, e.g. with chrony)" % ", ".join(
            "%s %.2f s" % (n, lead) for n, lead in ahead.items()
        )
