"""ModeCommander: the operator's keyboard (thesis Table 4.1, key map of the original code) for every drone.

Unlike the original (a nodelet whose onInit never returned and sent Trigger toggles), `initialize()` only loads the
parameters and subscribes to the drones' states; the key loop runs in the main thread afterwards (`main()`). Every
key reads the current states of all drones (`motion_optimizer/get_state`; a drone that does not answer is shown
as such, never with an older state), lets `control.commander_keys` compute one explicit target, sets it on every
drone through `set_mode` / `set_flag` / `set_search_circle` (calls in parallel, each with `service_timeout`) and
prints a table of every drone's state with the differing columns marked. docs/commander.md describes its use.
"""

import argparse
import os
import select
import sys
import termios
import threading
import time
import tty

import rosnode
import rospy
from geometry_msgs.msg import Point

from perception_formation.control.commander_keys import (
    KEY_HELP,
    DroneState,
    commands_for_key,
    commands_for_setting,
    format_state_table,
)
from perception_formation.nodelets.base import Component, ParamError
from perception_formation.params import Param, Rule, positive
from perception_formation.srv import (
    GetState,
    GetStateRequest,
    SetFlag,
    SetFlagRequest,
    SetMode,
    SetModeRequest,
    SetSearchCircle,
    SetSearchCircleRequest,
)

_FLAG_IDS = {
    "motion": SetFlagRequest.FLAG_MOTION,
    "ignore": SetFlagRequest.FLAG_IGNORE,
    "record": SetFlagRequest.FLAG_RECORD,
    "automatic": SetFlagRequest.FLAG_AUTOMATIC,
}
#: this drone's nodes that `q` stops (the components run alone or inside the manager pf_manager)
OWN_NODES = ("blob_det", "sens_fuse", "motion_optimizer", "pf_manager")
WARNINGS = (
    "drones must communicate; record the centroid (r twice) before motion on",
    "turn IGNORE on when returning to searching",
    "turn RECORDING off before enabling motion",
)


def drone_state(msg):
    """MotionState -> the commander's DroneState."""
    return DroneState(
        msg.mode,
        msg.motion_enabled,
        msg.ignore_detections,
        msg.recording_centroid,
        msg.automatic_search,
        msg.search_radius,
        (msg.search_center.x, msg.search_center.y),
        msg.slot_index,
        msg.coverage_fraction,
        msg.motion_off_reason or msg.hold_reason,
    )


def _request(command):
    """One commander_keys.Command -> (service suffix, service type, request)."""
    if command.kind == "mode":
        return "set_mode", SetMode, SetModeRequest(mode=command.value)
    if command.kind == "flag":
        return "set_flag", SetFlag, SetFlagRequest(flag=_FLAG_IDS[command.field], value=command.value)
    if command.kind == "radius":
        return "set_search_circle", SetSearchCircle, SetSearchCircleRequest(set_radius=True, radius=command.value)
    if command.kind == "center":
        x, y = command.value
        return "set_search_circle", SetSearchCircle, SetSearchCircleRequest(set_center=True, center=Point(x, y, 0.0))
    raise ValueError("unknown command kind %r" % (command.kind,))


class ModeCommander(Component):
    """Commands all drones of `uav_names`; `run_key`/`run_setting` return True only if every drone succeeded."""

    default_name = "mode_commander"

    def initialize(self):
        self.uav_names = self.load_uav_names()
        own_default = os.environ.get("UAV_NAME") or self.namespace.strip("/").split("/")[0]
        # empty = no own drone (ground station): `q` then stops nothing
        values = self.params(
            (
                Param("uav_name", str, own_default, Rule(lambda v, _: "/" not in v, "a drone name or empty")),
                Param("service_timeout", float, 2.0, positive("seconds per service call,")),
            )
        )
        self.uav_name, self.service_timeout = values["uav_name"], values["service_timeout"]
        self.is_initialized = True

    # -- service calls -----------------------------------------------------------------------------------------
    def _call_all(self, calls):
        """calls: key -> (service, type, request), run in parallel; key -> (response or None, error text)."""
        results = {}

        def work(key, service, srv_type, request):
            try:
                results[key] = (rospy.ServiceProxy(service, srv_type)(request), "")
            except (rospy.ServiceException, rospy.ROSException, OSError) as err:
                results[key] = (None, str(err).split("\n")[0] or type(err).__name__)

        threads = {}
        for key, (service, srv_type, request) in calls.items():
            target = self.guarded(work, "calling %s" % service)
            threads[key] = threading.Thread(target=target, args=(key, service, srv_type, request), daemon=True)
            threads[key].start()
        deadline = time.time() + self.service_timeout
        out = {}
        for key, thread in threads.items():
            thread.join(max(0.0, deadline - time.time()))
            out[key] = results.get(key, (None, "no answer within %.1f s" % self.service_timeout))
        return out

    def read_states(self):
        """uav -> DroneState from get_state, None for a drone that did not answer."""
        answers = self._call_all(
            {uav: ("/%s/motion_optimizer/get_state" % uav, GetState, GetStateRequest()) for uav in self.uav_names}
        )
        return {
            uav: drone_state(answers[uav][0].state) if answers[uav][0] is not None else None for uav in self.uav_names
        }

    def wait_for_drones(self, timeout):
        """Wait until every drone's get_state service exists; True when all appeared within timeout [s]."""
        deadline = time.time() + timeout
        for uav in self.uav_names:
            try:
                rospy.wait_for_service("/%s/motion_optimizer/get_state" % uav, max(0.1, deadline - time.time()))
            except rospy.ROSException:
                return False
        return True

    def send(self, commands):
        """Send the commands (in parallel); uav -> "" on success, else what went wrong."""
        calls = {}
        for index, command in enumerate(commands):
            suffix, srv_type, request = _request(command)
            calls[index] = ("/%s/motion_optimizer/%s" % (command.uav, suffix), srv_type, request)
        answers = self._call_all(calls)
        problems = {}
        for index, command in enumerate(commands):
            response, error = answers[index]
            if response is None:
                problem = error
            elif not response.success:
                problem = "refused: %s" % response.message
            else:
                problem = ""
            if problem or command.uav not in problems:
                problems[command.uav] = problem
        return problems

    # -- commands ------------------------------------------------------------------------------------------------
    def run_key(self, key):
        """Execute one key; print what was sent and the state table. True if every addressed drone succeeded."""
        states = self.read_states()
        action = commands_for_key(key, self.uav_names, states, own=self.uav_name)
        label = "[%s]" % ("space" if key == " " else "enter" if key in "\r\n" else key)
        if action.stop_own:
            ok = self.stop_own_nodes(label)
            self.show(self.read_states())
            return ok
        if action.error:
            print("%s %s" % (label, action.error), flush=True)
            self.show(states)
            return False
        if not action.commands:
            self.show(states)
            return True
        return self._execute(label + " " + action.description, action.commands)

    def run_setting(self, text, uav_names=None):
        """Execute one `name=value` on the given drones (default all); True if every drone succeeded."""
        commands = commands_for_setting(text, uav_names or self.uav_names)
        return self._execute("[set %s]" % text, commands)

    def _execute(self, label, commands):
        problems = self.send(commands)
        verdict = ", ".join("%s %s" % (uav, problem or "ok") for uav, problem in problems.items())
        print("%s -> %s" % (label, verdict), flush=True)
        self.show(self.read_states(), notes=problems)
        return not any(problems.values())

    def stop_own_nodes(self, label):
        """`q`: rosnode kill this drone's nodes that are running (the commander itself keeps running)."""
        if not self.uav_name:
            print("%s no own drone (uav_name is empty): nothing to stop" % label, flush=True)
            return True
        wanted = ["/%s/%s" % (self.uav_name, node) for node in OWN_NODES]
        try:
            running = set(rosnode.get_node_names())
        except rosnode.ROSNodeIOException as err:
            print("%s cannot list nodes: %s" % (label, err), flush=True)
            return False
        present = [name for name in wanted if name in running]
        if not present:
            print("%s none of %s is running" % (label, ", ".join(wanted)), flush=True)
            return True
        killed, failed = rosnode.kill_nodes(present)
        print("%s stopped %s%s" % (label, ", ".join(killed), ("; FAILED: " + ", ".join(failed)) if failed else ""))
        return not failed

    def show(self, states, notes=None):
        print(format_state_table(self.uav_names, states, own=self.uav_name, notes=notes), flush=True)

    def print_guide(self):
        lines = ["ModeCommander of %s for %s. Keys, no Enter:" % (self.uav_name or "-", ", ".join(self.uav_names))]
        lines += ["  %-14s %s" % item for item in KEY_HELP]
        lines += ["WARNING: " + text for text in WARNINGS]
        print("\n".join(lines), flush=True)


class KeyReader:
    """Single keys from stdin without Enter: cbreak mode on a terminal (restored on exit), plain reads otherwise."""

    def __init__(self, stream):
        self.fd = stream.fileno()
        self.saved = None

    def __enter__(self):
        if os.isatty(self.fd):
            self.saved = termios.tcgetattr(self.fd)
            tty.setcbreak(self.fd)
        return self

    def __exit__(self, *exc):
        if self.saved is not None:
            termios.tcsetattr(self.fd, termios.TCSADRAIN, self.saved)
        return False

    def read(self, timeout):
        """One key, None when none arrived within timeout [s], "" at end of input."""
        ready, _, _ = select.select([self.fd], [], [], timeout)
        if not ready:
            return None
        data = os.read(self.fd, 1)
        return data.decode(errors="replace") if data else ""


def interactive(commander):
    commander.print_guide()
    commander.show(commander.read_states())
    try:
        with KeyReader(sys.stdin) as keys:
            while not rospy.is_shutdown():
                key = keys.read(0.2)
                if key == "":
                    break
                if key is not None:
                    commander.run_key(key)
    except KeyboardInterrupt:
        pass
    return 0


def parse_args(argv):
    parser = argparse.ArgumentParser(
        prog="mode_commander",
        description="Command every drone of uav_names with the keys of the original ModeCommander. Without "
        "options: interactive (single keys, no Enter). With options: run them, print the states, exit 0 only if "
        "every drone answered success.",
    )
    parser.add_argument("--command", metavar="KEY", help="one key, e.g. m")
    parser.add_argument("--keys", metavar="'K K ...'", help="keys separated by spaces, run in order, e.g. 'r r 1 2 3'")
    parser.add_argument(
        "--set",
        metavar="NAME=VALUE",
        action="append",
        default=[],
        help="explicit setting on every drone: mode=searching|form_formation, motion|ignore|record|automatic=on|off, "
        "radius=<m>, center=<x>,<y> (repeatable, run in order)",
    )
    parser.add_argument("--uav", action="append", default=[], help="only these drones for --set (repeatable)")
    parser.add_argument("--wait", type=float, default=0.0, metavar="S", help="first wait up to S s for every drone")
    args = parser.parse_args(argv)
    if args.command is not None and args.keys is not None:
        parser.error("use either --command or --keys")
    if args.set and (args.command is not None or args.keys is not None):
        parser.error("use either --set or keys")
    if args.uav and not args.set:
        parser.error("--uav only applies to --set")
    return args


def main(argv=None):
    argv = rospy.myargv(argv=sys.argv if argv is None else argv)
    args = parse_args(argv[1:])
    keys = [args.command] if args.command is not None else (args.keys.split() if args.keys is not None else [])
    scripted = bool(keys or args.set)
    # a scripted call must not take over (and so kill) the interactive commander's node name
    rospy.init_node(ModeCommander.default_name, anonymous=scripted)
    commander = ModeCommander(rospy.get_name())
    try:
        commander.initialize()
        unknown = [uav for uav in args.uav if uav not in commander.uav_names]
        if unknown:
            raise ParamError("--uav %s not in uav_names %s" % (", ".join(unknown), commander.uav_names))
        for text in args.set:
            commands_for_setting(text, commander.uav_names)  # refuse a bad setting before sending anything
    except (ParamError, ValueError) as err:
        rospy.logfatal("[%s] refusing to start: %s", commander.name, err)
        return 2
    if args.wait > 0 and not commander.wait_for_drones(args.wait):
        print("not every drone of %s answered within %.1f s" % (commander.uav_names, args.wait), flush=True)
    if not scripted:
        return interactive(commander)
    ok = True
    for text in args.set:
        ok = commander.run_setting(text, args.uav or None) and ok
    for key in keys:
        ok = commander.run_key(key) and ok
    return 0 if ok else 1
