"""Colour table and colour sets: the original's defaults, YAML loading, validation naming the bad key."""

import copy
import os

import pytest
import yaml

from perception_formation.perception.color_sets import (
    DEFAULT_COLOR_SETS,
    DEFAULT_COLORS,
    parse_colors,
    select_color_set,
)

CONFIG = os.path.join(os.path.dirname(__file__), "..", "..", "config", "colors.yaml")


def test_default_sets_are_the_originals():
    assert [c.name for c in select_color_set("ground")] == ["red", "blue", "purple"]
    assert [c.name for c in select_color_set("water")] == ["red", "purple", "orange"]


def test_default_table_is_the_originals():
    table = parse_colors(DEFAULT_COLORS)
    assert [(b.lower, b.upper) for b in table["red"].bands] == [
        ((0, 50, 200), (10, 255, 255)),
        ((170, 50, 200), (180, 255, 255)),
    ]
    assert [(b.lower, b.upper) for b in table["blue"].bands] == [((75, 75, 177), (130, 255, 255))]
    assert [(b.lower, b.upper) for b in table["orange"].bands] == [((15, 75, 177), (25, 255, 255))]
    assert [(b.lower, b.upper) for b in table["yellow"].bands] == [((25, 100, 177), (35, 255, 255))]
    assert [(b.lower, b.upper) for b in table["green"].bands] == [((35, 100, 177), (75, 255, 255))]
    assert [(b.lower, b.upper) for b in table["purple"].bands] == [((140, 50, 200), (170, 255, 255))]


def test_config_yaml_matches_the_core_defaults():
    with open(CONFIG) as f:
        cfg = yaml.safe_load(f)
    assert cfg["colors"] == DEFAULT_COLORS
    assert cfg["color_sets"] == DEFAULT_COLOR_SETS
    assert cfg["color_set"] == "ground"


def test_unknown_set_is_refused_with_the_known_names():
    with pytest.raises(ValueError, match="unknown colour set 'sea'.*ground, water"):
        select_color_set("sea")


def test_set_with_undefined_colour_is_refused():
    with pytest.raises(ValueError, match="color_sets.mine uses undefined colour.*cyan"):
        select_color_set("mine", {"mine": ["red", "cyan"]})


def test_custom_set_and_range_from_a_dict():
    colors = copy.deepcopy(DEFAULT_COLORS)
    colors["cyan"] = {"bands": [{"h": [85, 95], "s": [100, 255], "v": [100, 255]}]}
    chosen = select_color_set("pool", {"pool": ["cyan", "red"]}, colors)
    assert [c.name for c in chosen] == ["cyan", "red"]
    assert chosen[0].bands[0].lower == (85, 100, 100)


@pytest.mark.parametrize(
    "spec, key",
    [
        ({"bands": [{"h": [0, 200], "s": [0, 255], "v": [0, 255]}]}, r"colors\.bad\.bands\[0\]\.h"),
        ({"bands": [{"h": [10, 5], "s": [0, 255], "v": [0, 255]}]}, r"colors\.bad\.bands\[0\]\.h"),
        ({"bands": [{"h": [0, 10], "s": [0, 256], "v": [0, 255]}]}, r"colors\.bad\.bands\[0\]\.s"),
        ({"bands": [{"h": [0, 10], "s": [0, 255], "v": [0.5, 255]}]}, r"colors\.bad\.bands\[0\]\.v"),
        ({"bands": [{"h": [0, 10], "s": [0, 255]}]}, r"colors\.bad\.bands\[0\]"),
        ({"bands": []}, r"colors\.bad\.bands"),
        ({"band": []}, r"colors\.bad has unknown key"),
        ({"bands": [{"h": [0, 10], "s": [0, 255], "v": [0, 255]}], "draw_bgr": [0, 0]}, r"colors\.bad\.draw_bgr"),
        ("red", r"colors\.bad must be a mapping"),
    ],
)
def test_bad_range_names_the_key(spec, key):
    with pytest.raises(ValueError, match=key):
        parse_colors({"bad": spec})
