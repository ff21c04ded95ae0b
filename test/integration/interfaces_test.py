#!/usr/bin/python3
"""Publishes and receives each perception_formation message, and serves and calls each service, through rospy."""

import inspect
import math
import threading
import unittest

import genpy
import rospy
import rostest

import perception_formation.msg as pf_msg
import perception_formation.srv as pf_srv


def _message_classes(module):
    return [c for _, c in inspect.getmembers(module, inspect.isclass) if issubclass(c, genpy.Message)]


def _filled(msg_class, seed=1.0):
    """An instance whose numeric fields are non-default, so a wrong serialisation cannot pass unnoticed."""
    msg = msg_class()
    for slot, slot_type in zip(msg.__slots__, msg._slot_types):
        value = getattr(msg, slot)
        if slot_type in ("float64", "float32"):
            setattr(msg, slot, seed + 0.25)
        elif slot_type.startswith(("int", "uint")) and "[" not in slot_type:
            setattr(msg, slot, 3)
        elif slot_type == "bool":
            setattr(msg, slot, True)
        elif slot_type == "string":
            setattr(msg, slot, "uav7")
        elif slot_type.startswith("float64[") and slot_type != "float64[]":
            setattr(msg, slot, [seed + i for i in range(len(value))])
        elif slot_type == "float64[]":
            setattr(msg, slot, [seed, 2.0 * seed])
        elif slot_type == "string[]":
            setattr(msg, slot, ["a", "b"])
        elif isinstance(value, genpy.Message):
            setattr(msg, slot, _filled(type(value), seed + 1.0))
    return msg


class InterfacesTest(unittest.TestCase):
    def test_every_message_round_trips(self):
        classes = _message_classes(pf_msg)
        self.assertGreaterEqual(len(classes), 7)
        for cls in classes:
            with self.subTest(message=cls._type):
                received = []
                event = threading.Event()
                topic = "/interfaces_test/" + cls.__name__

                def on_message(msg, received=received, event=event):
                    received.append(msg)
                    event.set()

                sub = rospy.Subscriber(topic, cls, on_message)
                pub = rospy.Publisher(topic, cls, queue_size=1, latch=True)
                sent = _filled(cls)
                if hasattr(sent, "header"):
                    sent.header.stamp = rospy.Time(12, 34)
                pub.publish(sent)
                self.assertTrue(event.wait(10.0), "no %s received" % cls._type)
                self.assertEqual(received[0], sent)
                sub.unregister()
                pub.unregister()

    def test_every_service_answers_with_state(self):
        services = [c for _, c in inspect.getmembers(pf_srv, inspect.isclass) if hasattr(c, "_request_class")]
        self.assertGreaterEqual(len(services), 4)
        for cls in services:
            with self.subTest(service=cls._type):
                name = "/interfaces_test/" + cls.__name__

                def handle(req, cls=cls):
                    resp = cls._response_class()
                    resp.state.uav_name = "uav7"
                    resp.state.search_radius = 4.5
                    resp.state.last_reference.x = math.nan
                    return resp

                server = rospy.Service(name, cls, handle)
                rospy.wait_for_service(name, timeout=10.0)
                resp = rospy.ServiceProxy(name, cls)(_filled(cls._request_class))
                self.assertEqual(resp.state.uav_name, "uav7")
                self.assertEqual(resp.state.search_radius, 4.5)
                self.assertTrue(math.isnan(resp.state.last_reference.x))
                server.shutdown()


if __name__ == "__main__":
    rospy.init_node("interfaces_test")
    rostest.rosrun("perception_formation", "interfaces", InterfacesTest)
