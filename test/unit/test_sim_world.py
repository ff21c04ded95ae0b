"""World files: the shipped worlds load as the thesis describes them, broken files are refused naming the field."""

import glob
import os

import numpy as np
import pytest
import yaml

from perception_formation.sim.world import hsv_color_class, load_world, parse_world, resolve_world_path

WORLDS = os.path.join(os.path.dirname(__file__), "..", "..", "config", "worlds")


def _load(name):
    return load_world(os.path.join(WORLDS, name + ".yaml"))


def test_every_shipped_world_loads_with_five_spawns():
    files = sorted(glob.glob(os.path.join(WORLDS, "*.yaml")))
    names = {os.path.basename(f)[:-5] for f in files}
    assert {"grass_plane_color_boxes", "test_1", "test_2", "test_3", "test_4", "plates_field"} <= names
    for f in files:
        world = load_world(f)
        assert len(world.spawns) >= 5
        spawns = np.array(world.spawns)
        gaps = np.linalg.norm(spawns[:, None, :] - spawns[None, :, :], axis=2) + np.eye(len(spawns)) * 99
        assert gaps.min() > 2.0, f  # spawns never collide
        for obj in world.objects:
            assert world.safety_area.contains_xy(obj.position[0], obj.position[1])


def test_grass_plane_color_boxes_is_the_thesis_world():
    world = _load("grass_plane_color_boxes")
    assert world.ground_size == (250.0, 250.0)
    assert len(world.objects) == 11
    assert all(o.shape == "cube" and o.size == 0.3 and o.position[2] == 0.0 for o in world.objects)
    xy = sorted((o.position[0], o.position[1]) for o in world.objects)
    assert xy == sorted([(5, 5), (8, 2), (7, 7), (3, 4), (9, 7), (5, 8), (2, 4), (3, 6), (9, 10), (7, 6), (9, 4)])
    classes = {o.name: c for o, c in world.detectable_objects()}
    # thesis 5.4: cyan/teal/blue/dark blue fall in the blue mask, red and pink in the red mask, dark red is missed
    assert classes["cyan_1"] == classes["teal_1"] == classes["dark_blue_1"] == "blue"
    assert classes["pink_1"] == classes["red_1"] == "red"
    assert "dark_red_1" not in classes
    assert world.objects[0].top_z == pytest.approx(0.15)


def test_test_worlds_and_plates():
    assert len(_load("test_1").objects) == 4
    assert len(_load("test_2").objects) == 8
    t3 = _load("test_3")
    assert sorted(abs(v) for o in t3.objects for v in o.position[:2]) == sorted([2, 2, 4, 4, 2, 4, 4, 2] * 2)
    assert len(_load("test_4").objects) == 2
    plates = _load("plates_field")
    assert {c for _, c in plates.detectable_objects()} == {"red", "blue"}
    assert all(o.shape in ("disc", "square") and 0.3 <= o.size <= 0.4 for o in plates.objects)


def test_hsv_color_class_follows_the_table():
    assert hsv_color_class((255, 0, 0)) == "red"
    assert hsv_color_class((0, 0, 255)) == "blue"
    assert hsv_color_class((200, 0, 220)) == "purple"
    assert hsv_color_class((191, 0, 0)) is None  # V below 200
    assert hsv_color_class((60, 120, 40)) is None  # grass green


def _valid():
    with open(os.path.join(WORLDS, "test_4.yaml")) as f:
        return yaml.safe_load(f)


@pytest.mark.parametrize(
    "mutate, field",
    [
        (lambda d: d["objects"][1].pop("color"), "objects[1].color"),
        (lambda d: d["objects"][0].__setitem__("shape", "sphere"), "objects[0].shape"),
        (lambda d: d["objects"][0].__setitem__("color", [1.0, 0.0, 2.0]), "objects[0].color[2]"),
        (lambda d: d["objects"][0].__setitem__("size", -1), "objects[0].size"),
        (lambda d: d["objects"][0].__setitem__("position", [1, 2]), "objects[0].position"),
        (lambda d: d["safety_area"].__setitem__("min_height", "low"), "safety_area.min_height"),
        (lambda d: d["safety_area"].pop("polygon"), "safety_area.polygon"),
        (lambda d: d.pop("spawns"), "spawns"),
        (lambda d: d["spawns"].__setitem__(2, [1.0, "x", 0.0]), "spawns[2][1]"),
        (lambda d: d["spawns"].__setitem__(0, [100.0, 0.0, 0.0]), "spawns[0]"),
        (lambda d: d["ground"].__setitem__("texture", "sand"), "ground.texture"),
        (lambda d: d["origin"].pop("latitude"), "origin.latitude"),
        (lambda d: d.__setitem__("objectz", []), "objectz"),
    ],
)
def test_a_broken_world_is_refused_naming_the_field(tmp_path, mutate, field):
    data = _valid()
    mutate(data)
    path = tmp_path / "broken.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(ValueError) as err:
        load_world(str(path))
    assert field in str(err.value)
    assert str(path) in str(err.value)


def test_parse_world_and_resolve_path():
    world = parse_world(_valid())
    assert world.name == "test_4"
    assert resolve_world_path("test_4", WORLDS).endswith("test_4.yaml")
    assert resolve_world_path("test_4.yaml", WORLDS).endswith("test_4.yaml")
    with pytest.raises(ValueError, match="no_such_world"):
        resolve_world_path("no_such_world", WORLDS)
    with pytest.raises(ValueError, match="has 8 spawns"):
        world.spawn_for(8)
