"""When an input's stamp is usable, and when the clock jumped backwards: the time checks on what arrives.

A message stamped too far ahead of the local clock or too long before it describes another moment than the one it
would be used at (fusion.input_bounds keeps the StampPolicy of the `max_future` and `max_age` bounds); a clock that
jumps backwards (a simulation restart, a bag loop) makes all kept state stale at once (SensFuse's ClockWatch).
"""

import numpy as np


class StampPolicy:
    """A stamp is usable when it is neither more than max_future ahead of now nor more than max_age behind it."""

    def __init__(self, max_future, max_age):
        if not (max_future >= 0.0 and max_age > 0.0):
            raise ValueError("max_future must be >= 0 and max_age > 0")
        self.max_future = float(max_future)
        self.max_age = float(max_age)

    def problem(self, stamp, now):
        """None if usable, else why not."""
        if not np.isfinite(stamp):
            return "non-finite stamp"
        if stamp > now + self.max_future:
            return "stamp %.3f s in the future" % (stamp - now)
        if stamp < now - self.max_age:
            return "stamp %.3f s old" % (now - stamp)
        return None


class ClockWatch:
    """Detects the clock jumping backwards (simulation restart, bag loop), after which all state must be reset."""

    def __init__(self, tolerance):
        if not tolerance >= 0.0:
            raise ValueError("tolerance must be >= 0")
        self.tolerance = float(tolerance)
        self.last = None

    def jumped_back(self, now):
        jumped = self.last is not None and now < self.last - self.tolerance
        self.last = now if self.last is None or jumped else max(self.last, now)
        return jumped
