"""The reference to the MRS control manager, sent from a worker thread: the control timer never waits for it.

The newest reference replaces one not yet sent; the call goes through a persistent ServiceProxy. A failed call is
logged and the next tick's reference is sent instead (a new connection); a call hanging longer than the timeout is
logged by `watchdog` (called by the timer) and its connection closed. Each send is guarded: nothing raised ends the
worker. `on_answer(success, message)`, when given, hears every answer of the control manager (not the failed calls).
"""

import threading
import time

import rospy
from mrs_msgs.srv import ReferenceStampedSrv

from perception_formation.nodelets.base import guarded

_WARN = 5.0


class ReferenceSender:
    """Sends the newest reference from a worker thread through a persistent ServiceProxy."""

    def __init__(self, service_name, timeout, log_name, on_answer=None):
        self.service_name = service_name
        self.on_answer = on_answer
        self.timeout = timeout
        self.log_name = log_name
        self.accepted = False
        self.refused = 0  # requests the control manager refused or that failed (diagnostics)
        self._pending = None
        self._proxy = None
        self._busy_since = None
        self._stop = False
        self._cond = threading.Condition()
        self._thread = threading.Thread(target=self._run, name="reference_sender", daemon=True)
        self._thread.start()

    def submit(self, request):
        """Queue `request`, replacing one not yet sent; never blocks."""
        with self._cond:
            self._pending = request
            self._cond.notify()

    def watchdog(self):
        """Called by the timer: close the connection of a call hanging longer than the timeout."""
        with self._cond:
            busy, proxy = self._busy_since, self._proxy
        if busy is not None and time.monotonic() - busy > self.timeout:
            rospy.logwarn_throttle(
                _WARN,
                "[%s] %s did not answer within %.2f s; closing the connection"
                % (self.log_name, self.service_name, self.timeout),
            )
            if proxy is not None:
                proxy.close()

    def stop(self):
        with self._cond:
            self._stop = True
            self._cond.notify()
        if self._proxy is not None:
            self._proxy.close()

    def _run(self):
        send = guarded(self._send_next, "sending a reference", self.log_name, self._on_failure)
        while not self._stop:
            send()

    def _on_failure(self, _err, _text):
        self.accepted = False
        with self._cond:
            self._proxy, self._busy_since = None, None

    def _send_next(self):
        """Wait for a request and send it (returns at once once stopped)."""
        with self._cond:
            while self._pending is None and not self._stop:
                self._cond.wait()
            if self._stop:
                return
            request, self._pending = self._pending, None
            if self._proxy is None:
                self._proxy = rospy.ServiceProxy(self.service_name, ReferenceStampedSrv, persistent=True)
            proxy = self._proxy
            self._busy_since = time.monotonic()
        answer = None
        try:
            response = proxy(request)
            self.accepted = bool(response.success)
            if not response.success:
                self.refused += 1
                rospy.logwarn_throttle(
                    _WARN, "[%s] control manager refused the reference: %s" % (self.log_name, response.message)
                )
            answer = (bool(response.success), response.message)
        except Exception as err:  # ServiceException, ROSException, socket errors of a closed connection
            self.accepted = False
            self.refused += 1
            rospy.logwarn_throttle(
                _WARN, "[%s] calling %s failed (retrying next tick): %s" % (self.log_name, self.service_name, err)
            )
            proxy.close()
            with self._cond:
                self._proxy = None
        finally:
            with self._cond:
                self._busy_since = None
        if answer is not None and self.on_answer is not None:
            self.on_answer(*answer)
