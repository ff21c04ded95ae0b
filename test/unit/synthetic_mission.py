"""Stand-ins for recorded messages and the event timeline of a synthetic mission, shared by the report's tests:
search 5-20 s, form-formation command at 20 s, hold 40-50 s, land at 50 s, bag 0-55 s."""

import json
from types import SimpleNamespace as NS

from perception_formation.tools.bag import BagData

SAFETY_AREA = {"polygon": [[-20, -20], [20, -20], [20, 20], [-20, 20]], "min_z": 0.0, "max_z": 10.0}


def point(p):
    """A geometry_msgs Point stand-in; a planar p is at 3 m."""
    return NS(x=float(p[0]), y=float(p[1]), z=float(p[2]) if len(p) > 2 else 3.0)


def header(t):
    return NS(stamp=NS(to_sec=lambda: float(t)), frame_id="")


def event(data, t, **fields):
    data.add("/mission/events", NS(data=json.dumps(dict(fields, time=t))), t)


def mission_timeline(uavs, **start):
    """BagData holding the mission's events: the start event (with `start`'s fields), phases, command, hold and
    result."""
    data = BagData()
    data.bag_start, data.bag_end = 0.0, 55.0
    event(data, 0.0, event="start", uavs=uavs, world="synthetic", safety_area=SAFETY_AREA, **start)
    for name, t in (("takeoff", 0.0), ("search", 5.0), ("form_formation", 20.0), ("hold", 40.0), ("land", 50.0)):
        event(data, t, event="phase", phase=name)
    event(data, 20.0, event="form_formation_command")
    event(data, 40.0, event="hold_start")
    event(data, 50.0, event="hold_end")
    event(data, 55.0, event="result", mission_success=True, reason="ok")
    return data
