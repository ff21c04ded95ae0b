"""The compat (or real) mrs_msgs types must be wire-identical to MRS: same md5sums as in mrs_interfaces.md."""

import importlib

import pytest

# Values from shared/reference/mrs_interfaces.md §1.1-1.4 (computed there with genmsg from the MRS sources).
MRS_MD5 = {
    "msg/Reference": "b7529b96025c54855f296c4413ac7578",
    "msg/ReferenceStamped": "3e37cd4d360107bbe8b9682f8ebc4650",
    "msg/Float64Stamped": "d053817de0764f9ee90dbc89c4cdd751",
    "msg/PoseWithCovarianceIdentified": "dcebff621732fb590dbf67c491184e03",
    "msg/PoseWithCovarianceArrayStamped": "3dc32bc5b82667712bb3f8fdf00477a4",
    # §1.4: the 1.0.2-1.0.4 diagnostics (a 1.5 control manager publishes other md5s; this package speaks 1.0.4)
    "msg/ControlManagerDiagnostics": "739e0d9e7c44e1a1b9b450d58889c80b",
    "msg/TrackerStatus": "7b7beb41d4138c0f4dea92d6c49a50c5",
    "msg/ControllerStatus": "2c5cfb0a2565df41de6873994aee57d2",
    "srv/ReferenceStampedSrv": "28cdbf41a017795fe55f4fe1bc97170e",
    "srv/ReferenceSrv": "d2bd04078f0e6934b3b579215143a7f4",
    "srv/Vec4": "023f7b397f1175bc8ddb57928281c1d4",
    "srv/Vec1": "9f12dd235d16c796b68c355a87389da0",
    "srv/String": "43ad6a9b380ac342e4b20e501a2fd46c",
}
MRS_REQUEST_MD5 = {
    "srv/ReferenceStampedSrv": "3e37cd4d360107bbe8b9682f8ebc4650",
    "srv/ReferenceSrv": "ea1afe6c64d205a530fee152f63401e2",
    "srv/Vec4": "6c0f8a43662c8b5ae9791fef095791e5",
    "srv/Vec1": "96f1fc969cebfe9056357b5db1aa501e",
}
ROS_KNOWN_MD5 = {
    ("std_msgs.msg", "Header"): "2176decaecbce78abc3b96ef049fabed",
    ("geometry_msgs.msg", "Pose"): "e45d45a5a1ce597b249e23fb30fc871f",
    ("nav_msgs.msg", "Odometry"): "cd5e73d190d741a2f92e81eda573aca7",
    ("std_srvs.srv", "Trigger"): "937c9679a518e3a18d831e57125ea522",
}


def _load(kind_name):
    kind, name = kind_name.split("/")
    return getattr(importlib.import_module("mrs_msgs." + kind), name)


@pytest.mark.parametrize("kind_name", sorted(MRS_MD5))
def test_mrs_type_md5_matches_mrs(kind_name):
    assert _load(kind_name)._md5sum == MRS_MD5[kind_name]


@pytest.mark.parametrize("kind_name", sorted(MRS_REQUEST_MD5))
def test_mrs_service_request_md5_matches_mrs(kind_name):
    assert _load(kind_name)._request_class._md5sum == MRS_REQUEST_MD5[kind_name]


@pytest.mark.parametrize("module,name", sorted(ROS_KNOWN_MD5))
def test_ros_base_types_are_the_reference_ones(module, name):
    """The md5s above were computed against these ROS definitions; a different ROS would invalidate them."""
    assert getattr(importlib.import_module(module), name)._md5sum == ROS_KNOWN_MD5[(module, name)]
