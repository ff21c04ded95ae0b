"""In-process transport for the components of one nodelet manager, as roscpp gives C++ nodelets.

rospy has none: a component subscribing to a topic another component of the same process publishes gets it
through a TCP connection to its own process, serialised, copied through the kernel and deserialised again. With
`install()` (the manager calls it before loading components) a message published in the process is handed as the
same object to the process's own subscribers of that topic, each on its own delivery thread with a queue of the
subscriber's queue_size (oldest dropped), as rospy's per-connection threads do; subscribers in other processes
still get it over TCPROS, and the process no longer opens TCP connections to itself.

`synchronous()` skips the delivery thread where a component says that is safe: a marked subscriber (a callback
that only stores or pairs the message, never blocks) is called in the publisher's thread, and a marked publisher
(one publishing from a thread of its own that may wait for its subscribers, e.g. BlobDet's frame worker) calls all
its in-process subscribers in its thread. Waking a delivery thread costs the publisher more than such a callback:
a futex wake-up that, on a busy machine, often leaves the publisher descheduled while it holds the GIL.

`install()` also drops the `time.sleep(0)` rospy's queued connections make after each message they queue for a
subscriber in another process (rospy/impl/tcpros_pubsub.py, "effectively yields the rest of the thread quantum"):
every such yield hands the GIL round the process's threads, once per remote subscriber and message, and BlobDet's
frame thread publishes to several (the simulator's lockstep, rosbag, the neighbours). The connection's writer
thread still sends every message in order, as soon as the publishing thread releases the GIL (at the latest after
the interpreter's 5 ms switch interval). Measured in docs/performance.md, item 15.

The contract is that of a C++ nodelet's ConstPtr: a published message is not changed afterwards, and a received
message is not changed by its receiver (several components may hold the same object).
"""

import collections
import io
import threading

import rospy
from rospy import topics
from rospy.impl import masterslave
from rospy.impl.registration import get_topic_manager
from rospy.impl.tcpros_pubsub import QueuedConnection

_lock = threading.Lock()
_installed = False


class _LocalConnection:
    """What rospy's receive_callback reads from a connection (statistics only)."""

    def __init__(self):
        self.callerid_pub = rospy.get_name()
        self.stat_bytes = 0


class _LocalLink:
    """Delivery of in-process messages to one subscribed topic: a bounded queue and a thread."""

    def __init__(self, impl):
        self.impl = impl
        size = impl.queue_size if impl.queue_size and impl.queue_size > 0 else None
        self.queue = collections.deque(maxlen=size)
        self.cond = threading.Condition()
        self.connection = _LocalConnection()
        self.thread = threading.Thread(target=self._run, name="intraprocess %s" % impl.resolved_name, daemon=True)
        self.thread.start()

    def push(self, message, callback=None):
        """Queue `message` for every callback of the topic not marked synchronous, or only for `callback`
        (cb, cb_args)."""
        with self.cond:
            self.queue.append((message, callback))
            self.cond.notify()

    def _run(self):
        while True:
            with self.cond:
                while not self.queue and not self.impl.closed:
                    self.cond.wait(1.0)
                if self.impl.closed:
                    return
                message, callback = self.queue.popleft()
            if callback is None:
                _invoke(self.impl, message, self.connection, synchronous=False)
            else:
                self.impl._invoke_callback(message, *callback)


def _is_synchronous(impl, cb):
    return any(cb is marked for marked in getattr(impl, "_pf_synchronous", ()))


def _invoke(impl, message, connection, synchronous):
    """Call the topic's callbacks that are (not) marked synchronous, as rospy's receive_callback calls them all."""
    called = False
    for cb, cb_args in impl.callbacks:
        if _is_synchronous(impl, cb) == synchronous:
            if not called and impl.statistics_logger:
                impl.statistics_logger.callback(message, connection.callerid_pub, connection.stat_bytes)
            called = True
            impl._invoke_callback(message, cb, cb_args)


def synchronous(endpoint):
    """A rospy.Subscriber: in-process publishers call its callback in their own thread (messages from other
    processes still arrive in rospy's receive thread). A rospy.Publisher: it calls every in-process subscriber
    of its topic in the publishing thread."""
    impl = endpoint.impl
    with _lock:
        if isinstance(endpoint, rospy.Publisher):
            impl._pf_in_thread = True
        else:
            impl._pf_synchronous = tuple(getattr(impl, "_pf_synchronous", ())) + (endpoint.callback,)


def _link(impl):
    with _lock:
        link = getattr(impl, "_pf_local_link", None)
        if link is None or link.impl is not impl:
            link = _LocalLink(impl)
            impl._pf_local_link = link
        return link


def _for(impl, message):
    """What the subscriber `impl` gets of `message`: the object itself when it subscribed with the message's type;
    the serialized bytes as a rospy.AnyMsg when it subscribed to any type (Component.subscribe_bounded reads the
    size before it deserializes); None for a subscriber of another type."""
    if impl.data_class is rospy.AnyMsg:
        buff = io.BytesIO()
        message.serialize(buff)
        raw = rospy.AnyMsg()
        raw._buff = buff.getvalue()
        return raw
    if impl.data_class._md5sum == message._md5sum and impl.data_class._type == message._type:
        return message
    return None


def _stamp_header(message, resolved_name, latched):
    """The connection header a TCPROS message carries (tf2's listener reads the publisher's callerid from it)."""
    if getattr(message, "_connection_header", None) is None:
        message._connection_header = {
            "callerid": rospy.get_name(),
            "topic": resolved_name,
            "type": message._type,
            "md5sum": message._md5sum,
            "latching": "1" if latched else "0",
        }


def _local_subscriber(resolved_name):
    impl = get_topic_manager().get_subscriber_impl(resolved_name)
    if impl is None or impl.closed or not impl.callbacks:
        return None
    return impl


def deliver(publisher_impl, message):
    """Hand `message` to this process's subscribers of the publisher's topic."""
    impl = _local_subscriber(publisher_impl.resolved_name)
    if impl is None:
        return
    _stamp_header(message, publisher_impl.resolved_name, publisher_impl.is_latch)
    local = _for(impl, message)
    if local is None:
        return
    if getattr(publisher_impl, "_pf_in_thread", False):
        impl.receive_callback([local], _LocalConnection())
        return
    callbacks = impl.callbacks
    if not all(_is_synchronous(impl, cb) for cb, _ in callbacks):
        _link(impl).push(local)
    if any(_is_synchronous(impl, cb) for cb, _ in callbacks):
        _invoke(impl, local, _LocalConnection(), synchronous=True)


def _queue_without_yield(self, data):
    """QueuedConnection.write_data without its time.sleep(0): queue `data` for the connection's writer thread."""
    with self._lock:
        if self._error:  # an error of the writer thread is raised to the next publisher, as rospy does
            error, self._error = self._error, None
            raise error
        if self._queue_size > 0 and len(self._queue) == self._queue_size:
            del self._queue[0]
        self._queue.append(data)
        self._cond_data_available.notify()
    return True


def install():
    """Patch rospy in this process (idempotent): local delivery, no TCP to itself, local subscribers counted, no
    yield after a message queued for another process."""
    global _installed
    with _lock:
        if _installed:
            return
        _installed = True

    connect_topic = masterslave.ROSHandler._connect_topic

    def _connect_topic(self, topic, pub_uri):
        if self.uri and pub_uri.rstrip("/") == self.uri.rstrip("/"):
            return 1, "in-process", 0  # delivered by deliver(), never through a socket to ourselves
        return connect_topic(self, topic, pub_uri)

    publish = topics._PublisherImpl.publish

    def _publish(self, message, connection_override=None):
        result = publish(self, message, connection_override)
        if connection_override is None and not self.closed:
            deliver(self, message)
        return result

    add_callback = topics._SubscriberImpl.add_callback

    def _add_callback(self, cb, cb_args):
        add_callback(self, cb, cb_args)
        publisher = get_topic_manager().get_publisher_impl(self.resolved_name)
        if publisher is not None and publisher.is_latch and publisher.latch is not None:
            _stamp_header(publisher.latch, self.resolved_name, True)
            local = _for(self, publisher.latch)
            if local is not None:
                _link(self).push(local, (cb, cb_args))

    get_num_connections = topics.Publisher.get_num_connections

    def _get_num_connections(self):
        local = 1 if self.impl is not None and _local_subscriber(self.impl.resolved_name) is not None else 0
        return get_num_connections(self) + local

    masterslave.ROSHandler._connect_topic = _connect_topic
    QueuedConnection.write_data = _queue_without_yield
    topics._PublisherImpl.publish = _publish
    topics._SubscriberImpl.add_callback = _add_callback
    topics.Publisher.get_num_connections = _get_num_connections
