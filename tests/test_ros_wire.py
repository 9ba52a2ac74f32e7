"""rmw_zenoh's names computed here, checked against values published by others: the RIHS01 type hashes
(REP-2011, rosidl_generator_type_description's algorithm) and the endpoint GIDs (XXH3-128 of the token)."""

from __future__ import annotations

import pytest

pytest.importorskip("rosbags")
pytest.importorskip("xxhash")

from sotshell.remote import ros_command  # noqa: E402
from sotshell.tools.ros import messages as M  # noqa: E402
from sotshell.tools.ros import wire  # noqa: E402

STRING = "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18"

# Hashes published by others. rmw_zenoh's docs/design.md: std_msgs/msg/String (the chatter example) and the
# service example_interfaces/srv/AddTwoInts; the others: the same values in several independent projects'
# tables of Jazzy's hashes (rmw_zenoh keys, msgspec/Rust/Go message tables).
KNOWN = {
    "std_msgs/msg/String": STRING,
    "sensor_msgs/msg/JointState": "RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e",
    "std_msgs/msg/Float64MultiArray": "RIHS01_1025ddc6b9552d191f89ef1a8d2f60f3d373e28b283d8891ddcc974e8c55397f",
    "std_msgs/msg/UInt32": "RIHS01_a5c874829b752bc5fa190024b0ad76f578cc278271e855c7d02a818b3516fb4a",
    "geometry_msgs/msg/Twist": "RIHS01_9c45bf16fe0983d80e3cfe750d6835843d265a9a6c46bd2e609fcddde6fb8d2a",
    # a .msg `char` is IDL's uint8 for rosidl (type id 3, not 13): these two hold one
    "std_msgs/msg/Char": "RIHS01_3ad2d04dd29ba19d04b16659afa3ccaedd691914b02a64e82e252f2fa6a586a9",
    "service_msgs/msg/ServiceEventInfo": "RIHS01_41bcbbe07a75c9b52bc96bfd5c24d7f0fc0a08c0cb7921b3373c5732345a6f45",
}


@pytest.mark.parametrize("msgtype", sorted(KNOWN))
def test_message_hashes_are_the_published_ones(msgtype):
    assert wire.type_hash(msgtype) == KNOWN[msgtype]


def test_every_published_kind_hashes_as_rosbags_where_no_char_is_involved():
    """The topics' types (none holds a char): our hash is rosbags' own; with a char rosbags' differs (13)."""
    ts = M.typestore()
    for kind in M.KINDS.values():
        assert wire.type_hash(kind.msgtype) == ts.hash_rihs01(kind.msgtype), kind.msgtype
    assert ts.hash_rihs01("std_msgs/msg/Char") != KNOWN["std_msgs/msg/Char"]


def test_service_hashes_are_the_published_ones():
    # rmw_zenoh docs/design.md: 2/add_two_ints/example_interfaces::srv::dds_::AddTwoInts_/RIHS01_e118de6b...
    assert wire.service_hash("example_interfaces/srv/AddTwoInts", "int64 a\nint64 b\n", "int64 sum\n") == \
        "RIHS01_e118de6bf5eeb66a2491b5bda11202e7b68f198d6f67922cf30364858239c81a"
    # an empty request (rosidl's structure_needs_at_least_one_member); the key a Trigger server is called on
    assert wire.service_hash("std_srvs/srv/Trigger", "", "bool success\nstring message\n") == \
        "RIHS01_eeff2cd6fa5ad9d27cdf4dec64818317839b62f212a91e6b5304b634b2062c5f"
    h = ros_command.service_hash()
    assert h.startswith(wire.RIHS01_PREFIX) and len(h) == 7 + 64
    assert h == wire.service_hash(ros_command.SRV_TYPE, "string input\n",
                                  "string result\nstring standardoutput\nstring standarderror\n")


def test_a_field_order_or_name_changes_the_hash():
    a = wire.service_hash("p/srv/S", "int64 a\nint64 b\n", "int64 sum\n")
    assert a != wire.service_hash("p/srv/S", "int64 b\nint64 a\n", "int64 sum\n")
    assert a != wire.service_hash("p/srv/T", "int64 a\nint64 b\n", "int64 sum\n")


# GIDs of three tokens (63, 184 and 246 bytes: XXH3's three length regimes) given by rmw_zenoh's own
# simplified_xxhash3.cpp (ros2/rmw_zenoh, rmw_zenoh_cpp/src/detail/), compiled with g++ and fed each token, the
# GID's bytes those of liveliness_utils.cpp (memcpy of low64, then high64, on a little-endian machine).
_LONG_NS = "%a%very%long%namespace%for%a%topic%name%that%goes%on%and%on%chatter"
GIDS = {
    "@ros2_lv/2/aac3178e146ba6f1fc6e6a4085e77f21/0/0/NN/%/%/listener": "49877999dacb858702d11ac823785912",
    f"@ros2_lv/2/8b20917502ee955ac4476e0266340d5c/0/10/MP/%/%/talker/%chatter/std_msgs::msg::dds_::String_/"
    f"{STRING}/::,7:,:,:,,": "ac170f31eadcd9ff0cd86d7a17907d1c",
    f"@ros2_lv/0/aac3178e146ba6f1fc6e6a4085e77f21/0/10/MS/%/%/listener/{_LONG_NS}/std_msgs::msg::dds_::String_/"
    f"{STRING}/::,10:,:,:,,": "87384cd6c54effa35e9d7b0aba7d0465",
}


@pytest.mark.parametrize("token", sorted(GIDS))
def test_gids_are_rmw_zenohs_xxh3_of_the_token(token):
    assert wire.gid(token).hex() == GIDS[token]
    assert len(wire.gid(token)) == wire.GID_SIZE
