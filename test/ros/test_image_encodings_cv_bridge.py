"""BlobDet's hand-written image conversion against cv_bridge, for both encodings of each kind.

Where they agree (every well-formed image, either byte order) the arrays are identical. Where they differ is why
the hand path is kept (docs/deviations.md): cv_bridge's Python imgmsg_to_cv2 ignores `step`, so an image whose
rows are padded comes out sheared, and a message whose data is too short fails inside numpy with a TypeError
instead of a message naming the sizes.
"""

import numpy as np
import pytest
from cv_bridge import CvBridge
from sensor_msgs.msg import Image

from perception_formation.nodelets.blob_det import bgr_image_msg, image_to_array
from perception_formation.perception.blob_detector import to_bgr
from perception_formation.perception.image_encodings import BGR8, COLOR_ENCODINGS, DEPTH_ENCODINGS, DEPTH_M, LAYOUT

BRIDGE = CvBridge()
W, H = 64, 48


def sample(encoding, rng):
    dtype, channels = LAYOUT[encoding]
    shape = (H, W, channels) if channels > 1 else (H, W)
    if encoding == DEPTH_M:
        array = rng.uniform(0.2, 15.0, shape).astype(np.float32)
        array[0, :3] = (np.nan, np.inf, 0.0)  # the no-data values
        return array
    return rng.integers(0, np.iinfo(dtype).max, shape, endpoint=True).astype(dtype)


def message(array, encoding, bigendian=False, pad=0):
    dtype = np.dtype(LAYOUT[encoding][0]).newbyteorder(">" if bigendian else "<")
    rows = array.astype(dtype).reshape(H, -1).view(np.uint8)
    if pad:
        rows = np.hstack([rows, np.zeros((H, pad), np.uint8)])
    msg = Image(height=H, width=W, encoding=encoding, is_bigendian=bigendian, step=rows.shape[1])
    msg.data = rows.tobytes()
    return msg


@pytest.mark.parametrize("encoding", COLOR_ENCODINGS + DEPTH_ENCODINGS)
@pytest.mark.parametrize("bigendian", [False, True])
def test_hand_conversion_equals_cv_bridge(encoding, bigendian):
    rng = np.random.default_rng(3)
    array = sample(encoding, rng)
    msg = message(array, encoding, bigendian)
    ours = image_to_array(msg, COLOR_ENCODINGS + DEPTH_ENCODINGS)
    theirs = BRIDGE.imgmsg_to_cv2(msg, "passthrough")
    assert ours.dtype == np.dtype(LAYOUT[encoding][0]) and ours.shape == theirs.shape
    np.testing.assert_array_equal(ours, np.asarray(theirs, dtype=ours.dtype))
    np.testing.assert_array_equal(ours, array)


@pytest.mark.parametrize("encoding", COLOR_ENCODINGS)
def test_colour_conversion_to_bgr_equals_cv_bridge(encoding):
    array = sample(encoding, np.random.default_rng(4))
    msg = message(array, encoding)
    ours = to_bgr(image_to_array(msg, COLOR_ENCODINGS), encoding)
    np.testing.assert_array_equal(ours, BRIDGE.imgmsg_to_cv2(msg, BGR8))


def test_debug_image_message_equals_cv_bridge():
    bgr = sample(BGR8, np.random.default_rng(5))
    ours = bgr_image_msg(Image().header, bgr)
    theirs = BRIDGE.cv2_to_imgmsg(bgr, BGR8)
    assert (ours.height, ours.width, ours.encoding, ours.step) == (
        theirs.height,
        theirs.width,
        theirs.encoding,
        theirs.step,
    )
    assert bytes(ours.data) == bytes(theirs.data)


@pytest.mark.parametrize("encoding", COLOR_ENCODINGS + DEPTH_ENCODINGS)
def test_padded_rows_only_the_hand_path_reads_correctly(encoding):
    array = sample(encoding, np.random.default_rng(6))
    msg = message(array, encoding, pad=8)
    np.testing.assert_array_equal(image_to_array(msg, COLOR_ENCODINGS + DEPTH_ENCODINGS), array)
    theirs = BRIDGE.imgmsg_to_cv2(msg, "passthrough")  # reads width * pixel bytes per row, ignoring step
    assert not np.array_equal(np.asarray(theirs), array, equal_nan=True)


def test_short_data_is_a_clear_error_only_on_the_hand_path():
    msg = message(sample(BGR8, np.random.default_rng(7)), BGR8)
    msg.data = msg.data[: len(msg.data) // 2]
    with pytest.raises(ValueError, match="malformed image"):
        image_to_array(msg, COLOR_ENCODINGS)
    with pytest.raises(TypeError):  # numpy's "buffer is too small", not a CvBridgeError
        BRIDGE.imgmsg_to_cv2(msg, "passthrough")
