"""NewestWorker (nodelets/base.py), BlobDet's frame queue: the newest item waits, older ones are dropped, and the
thread that hands items over never waits for the work."""

import threading
import time

from perception_formation.nodelets.base import NewestWorker


def test_a_slow_consumer_gets_the_newest_item_and_the_producer_never_waits():
    started, release, done = threading.Event(), threading.Event(), []

    def work(k, tag):
        if k == 0:
            started.set()
            release.wait(10.0)
        done.append((k, tag, threading.get_ident()))

    worker = NewestWorker(work, "test frames")
    worker.put(0, "a")
    assert started.wait(10.0)
    t0 = time.monotonic()
    for k in range(1, 6):  # handed over while item 0 is still being worked on
        worker.put(k, "a")
    assert time.monotonic() - t0 < 0.5  # put() returned at once
    release.set()
    deadline = time.monotonic() + 10.0
    while len(done) < 2 and time.monotonic() < deadline:
        time.sleep(0.01)
    time.sleep(0.1)
    assert [(k, tag) for k, tag, _ in done] == [(0, "a"), (5, "a")]  # 1-4 were stale
    assert worker.dropped == 4
    assert done[0][2] != threading.get_ident()
    worker.close()


def test_close_ends_the_thread():
    worker = NewestWorker(lambda *item: None, "test frames")
    worker.put(1)
    worker.close()
    worker._thread.join(5.0)
    assert not worker._thread.is_alive()
