"""The batched check of an object map or a frame of detections decides exactly as the object-by-object check.

InputBounds.problem_of_objects and problem_of_detections decide a usable list for all its entries at once and
fall back to the per-entry check (which names the first problem) otherwise; the two must never disagree on
whether a list is usable, nor on the sentence of a refused one.
"""

import math

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from perception_formation.fusion.input_validation import InputBounds, _first
from perception_formation.safety_area import SafetyArea

#: non-convex: an L whose notch holds points near, but outside, the border
L_SHAPE = SafetyArea([[-30, -30], [30, -30], [30, 0], [0, 0], [0, 30], [-30, 30]], 0.5, 10.0)

POSITIONS = {
    "inside": [1.0, -2.0, 0.1],
    "notch_within_margin": [5.0, 5.0, 0.1],
    "notch_beyond_margin": [20.0, 20.0, 0.1],
    "on_border": [30.0, -10.0, 0.1],
    "too_high": [1.0, -2.0, 25.0],
    "above_object_height": [1.0, -2.0, 3.0],
    "below_band": [1.0, -2.0, -20.0],
    "nan": [math.nan, 0.0, 0.0],
    "inf": [0.0, math.inf, 0.0],
    "absurd": [1e200, 0.0, 0.0],
    "two_values": [1.0, 2.0],
}
COVARIANCES = {
    "usable": 0.01 * np.eye(3),
    "correlated": [[0.02, 0.01, 0.0], [0.01, 0.02, 0.0], [0.0, 0.0, 0.05]],
    "asymmetric": [[0.02, 0.01, 0.0], [0.0, 0.02, 0.0], [0.0, 0.0, 0.05]],
    "tiny": 1e-12 * np.eye(3),
    "indefinite": np.diag([0.01, -0.01, 0.01]),
    "huge": 1e5 * np.eye(3),
    "nan": np.full((3, 3), math.nan),
    "flat_nine": list(0.01 * np.eye(3).ravel()),
    "four_values": [0.01, 0.0, 0.0, 0.01],
}

entries = st.tuples(
    st.sampled_from(["red", "blue", ""]),
    st.sampled_from(sorted(POSITIONS)),
    st.sampled_from(sorted(COVARIANCES)),
)


def materialise(spec):
    return [(color, POSITIONS[p], COVARIANCES[c]) for color, p, c in spec]


@settings(max_examples=300, deadline=None)
@given(st.lists(entries, max_size=12), st.booleans())
def test_a_map_is_refused_exactly_when_an_object_is_with_the_same_sentence(spec, with_area):
    bounds = InputBounds(L_SHAPE if with_area else None)
    objects = materialise(spec)
    expected = _first(bounds.problem_of_object(c, p, m, "objects[%d]" % i) for i, (c, p, m) in enumerate(objects))
    assert bounds.problem_of_objects(objects) == expected


@settings(max_examples=300, deadline=None)
@given(st.lists(entries, max_size=12))
def test_a_frame_is_refused_exactly_when_a_detection_is_with_the_same_sentence(spec):
    bounds = InputBounds(L_SHAPE)
    detections = materialise(spec)
    expected = _first(
        bounds.problem_of_detection(c, p, m, "detections[%d]" % i) for i, (c, p, m) in enumerate(detections)
    )
    assert bounds.problem_of_detections(detections) == expected


def test_the_common_case_takes_the_batched_path():
    """A usable ten-object map is decided without the per-object check (which would cost 10 eigen-solutions)."""
    bounds = InputBounds(L_SHAPE)
    calls = []
    bounds.problem_of_object = lambda *a, **k: calls.append(a) or None
    objects = materialise([("red", "inside", "correlated")] * 10)
    assert bounds.problem_of_objects(objects) is None and not calls
