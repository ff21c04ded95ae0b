"""The coverage mission's wait after a disc: agreement, or maps that cannot be aligned, or neither (timeout)."""

import pytest

from perception_formation.tools import mission as mission_module
from perception_formation.tools.mission import UNALIGNED_SETTLE_S, Mission


class ScriptedTeam:
    """agreed_estimate / unaligned_estimate as functions of the mission's clock."""

    def __init__(self, clock, agreed_from=None, unaligned_from=None):
        self.clock, self.agreed_from, self.unaligned_from = clock, agreed_from, unaligned_from

    def agreed_estimate(self):
        t = self.clock[0]
        return ((1.0, 2.0), 5) if self.agreed_from is not None and t >= self.agreed_from else None

    def unaligned_estimate(self):
        t = self.clock[0]
        agreed = self.agreed_estimate() is not None
        return (
            ((3.0, 4.0), 2.5) if not agreed and self.unaligned_from is not None and t >= self.unaligned_from else None
        )

    def newly_dead(self):
        return []

    def progress(self):
        return ""


def scripted_mission(monkeypatch, **team):
    """A Mission without ROS whose clock advances 0.5 s per poll of wait_until."""
    clock = [0.0]
    mission = Mission.__new__(Mission)
    mission.team, mission.phase = ScriptedTeam(clock, **team), "search"
    mission.now = lambda: clock[0]

    def sleep(_seconds):
        clock[0] += 0.5

    monkeypatch.setattr(mission_module.time, "sleep", sleep)
    return mission, clock


def test_agreement_is_taken_as_soon_as_it_comes(monkeypatch):
    mission, clock = scripted_mission(monkeypatch, agreed_from=4.0, unaligned_from=1.0)
    assert mission.wait_for_agreement_or_unaligned() is None
    assert clock[0] == pytest.approx(4.0)  # the maps were unaligned for 3 s, less than the settle time


def test_maps_that_stay_unaligned_are_not_waited_for_beyond_the_settle_time(monkeypatch):
    mission, clock = scripted_mission(monkeypatch, unaligned_from=2.0)
    assert mission.wait_for_agreement_or_unaligned() == ((3.0, 4.0), 2.5)
    assert clock[0] == pytest.approx(2.0 + UNALIGNED_SETTLE_S)


def test_neither_is_a_timeout(monkeypatch):
    mission, clock = scripted_mission(monkeypatch)
    assert mission.wait_for_agreement_or_unaligned() is False
    assert clock[0] > mission_module.AGREEMENT_TIMEOUT_S
