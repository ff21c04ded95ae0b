"""Key map of the original ModeCommander turned into explicit commands for every drone (commander_keys)."""

import pytest

from perception_formation.control.commander_keys import (
    Command,
    DroneState,
    commands_for_key,
    commands_for_setting,
    diverging_columns,
    format_state_table,
    is_key,
    parse_setting,
)
from perception_formation.control.motion_modes import FORM_FORMATION, SEARCHING

UAVS = ["uav1", "uav2", "uav3"]


def state(mode=SEARCHING, motion=False, ignore=True, record=False, automatic=False, radius=2.0, center=(0.0, 0.0)):
    return DroneState(mode, motion, ignore, record, automatic, radius, center, -1)


def same(**kwargs):
    return {uav: state(**kwargs) for uav in UAVS}


def values(action):
    return {(c.uav, c.kind, c.field): c.value for c in action.commands}


def test_mode_key_sets_the_opposite_of_the_common_mode_on_every_drone():
    action = commands_for_key("m", UAVS, same(mode=SEARCHING), own="uav1")
    assert action.error == ""
    assert action.commands == [Command(uav, "mode", "mode", FORM_FORMATION) for uav in UAVS]
    back = commands_for_key("M", UAVS, same(mode=FORM_FORMATION), own="uav1")
    assert {c.value for c in back.commands} == {SEARCHING}


def test_mode_key_converges_diverged_drones_to_form_formation():
    states = same(mode=FORM_FORMATION)
    states["uav2"] = state(mode=SEARCHING)
    action = commands_for_key("m", UAVS, states)
    assert [c.value for c in action.commands] == [FORM_FORMATION] * 3


@pytest.mark.parametrize(
    "key, flag, common, expected, diverged",
    [("i", "ignore", True, False, True), ("r", "record", False, True, False), ("c", "automatic", True, False, False)],
)
def test_flag_keys_toggle_the_common_value_and_converge_when_diverged(key, flag, common, expected, diverged):
    action = commands_for_key(key, UAVS, same(**{flag: common}))
    assert action.commands == [Command(uav, "flag", flag, expected) for uav in UAVS]
    states = same(**{flag: common})
    states["uav3"] = state(**{flag: not common})
    assert {c.value for c in commands_for_key(key.upper(), UAVS, states).commands} == {diverged}


def test_digit_toggles_motion_of_the_kth_drone_only():
    states = same(motion=False)
    states["uav2"] = state(motion=True)
    assert commands_for_key("2", UAVS, states).commands == [Command("uav2", "flag", "motion", False)]
    assert commands_for_key("3", UAVS, states).commands == [Command("uav3", "flag", "motion", True)]


def test_digits_generalise_to_n_drones_up_to_eight():
    uavs = ["uav%d" % i for i in range(1, 10)]
    states = {uav: state() for uav in uavs}
    assert commands_for_key("8", uavs, states).commands == [Command("uav8", "flag", "motion", True)]
    # 9 keeps its original meaning (radius -1), never drone 9
    nine = commands_for_key("9", uavs, states)
    assert {c.kind for c in nine.commands} == {"radius"} and len(nine.commands) == 9


def test_digit_beyond_the_drone_list_or_unknown_state_sends_nothing():
    action = commands_for_key("4", UAVS, same())
    assert action.commands == [] and "no drone 4" in action.error
    states = same()
    states["uav1"] = None
    action = commands_for_key("1", UAVS, states)
    assert action.commands == [] and "unknown" in action.error


def test_radius_keys_step_from_the_own_drone_and_set_one_value_everywhere():
    states = same(radius=3.0)
    states["uav2"] = state(radius=4.0)
    up = commands_for_key("0", UAVS, states, own="uav1")
    assert up.commands == [Command(uav, "radius", "radius", 4.0) for uav in UAVS]
    down = commands_for_key("9", UAVS, states, own="uav2")
    assert {c.value for c in down.commands} == {3.0}


def test_reference_drone_falls_back_to_the_first_answering_drone():
    states = same(radius=5.0)
    states["uav1"] = None
    states["uav2"] = state(radius=7.0)
    action = commands_for_key("0", UAVS, states, own="uav1")
    assert {c.value for c in action.commands} == {8.0}
    # the silent drone is still commanded (it gets the same value when it comes back)
    assert [c.uav for c in action.commands] == UAVS
    # a ground station (own not in uav_names) uses the first drone
    assert {c.value for c in commands_for_key("9", UAVS, same(radius=5.0), own="ground").commands} == {4.0}


@pytest.mark.parametrize("key, delta", [("w", (1.0, 0.0)), ("s", (-1.0, 0.0)), ("a", (0.0, 1.0)), ("d", (0.0, -1.0))])
def test_centre_keys_follow_the_original_code_a_is_plus_y(key, delta):
    action = commands_for_key(key, UAVS, same(center=(2.0, 3.0)), own="uav1")
    assert action.commands == [Command(uav, "center", "center", (2.0 + delta[0], 3.0 + delta[1])) for uav in UAVS]


def test_q_stops_own_nodes_and_sends_nothing():
    action = commands_for_key("q", UAVS, same(), own="uav2")
    assert action.stop_own and action.commands == []
    assert not is_key("Q")
    assert commands_for_key("Q", UAVS, same()).error


def test_nothing_is_sent_without_answers_or_for_unknown_keys():
    assert "no drone answered" in commands_for_key("m", UAVS, {uav: None for uav in UAVS}).error
    assert "unknown key" in commands_for_key("x", UAVS, same()).error
    refresh = commands_for_key(" ", UAVS, same())
    assert refresh.commands == [] and refresh.error == ""
    assert commands_for_key("m", [], {}).error


def test_settings_of_the_non_interactive_form():
    assert parse_setting("mode=form_formation") == ("mode", "mode", FORM_FORMATION)
    assert parse_setting("motion=on") == ("flag", "motion", True)
    assert parse_setting("automatic=off") == ("flag", "automatic", False)
    assert parse_setting("radius=6.5") == ("radius", "radius", 6.5)
    assert parse_setting("center=1,-2") == ("center", "center", (1.0, -2.0))
    assert commands_for_setting("ignore=off", ["a", "b"]) == [Command(u, "flag", "ignore", False) for u in "ab"]
    for bad in ("mode=fly", "motion=maybe", "radius=-1", "radius=nan", "center=1", "speed=3", "mode"):
        with pytest.raises(ValueError):
            parse_setting(bad)


def test_state_table_marks_diverging_shared_columns_only():
    states = same()
    states["uav2"] = state(mode=FORM_FORMATION, motion=True)
    states["uav3"] = None
    assert diverging_columns(UAVS, states) == ["mode"]  # motion differs per drone by design
    table = format_state_table(UAVS, states, own="uav1", notes={"uav2": "refused"})
    lines = table.splitlines()
    assert lines[0].split()[:3] == ["uav", "mode*", "motion"]
    assert lines[1].startswith("> uav1") and "searching*" in lines[1]
    assert lines[2].startswith("  uav2") and "formation*" in lines[2] and lines[2].endswith("<- refused")
    assert all(len(line) < 80 for line in lines if "<-" not in line)
    assert "no answer" in lines[3]
    assert lines[-1] == "* drones differ in: mode"
    assert "*" not in format_state_table(UAVS, same(), own="uav1")


def test_state_table_says_why_a_drone_does_not_fly():
    states = same()
    why = "motion off: the control manager refused 10 references in a row (last: not flying)"
    states["uav2"] = states["uav2"]._replace(why=why)
    lines = format_state_table(UAVS, states, own="uav1").splitlines()
    assert lines[2].startswith("  uav2") and lines[2].endswith("<- " + why)
    assert "<-" not in lines[1] and "<-" not in lines[3]
    # the answer of a command just sent takes precedence
    assert format_state_table(UAVS, states, notes={"uav2": "refused"}).splitlines()[2].endswith("<- refused")
