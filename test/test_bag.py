"""rosbag2 MCAP files (``io.bag``): written chunk by chunk, read back as presentations."""

import json

import numpy as np
import pytest

from bumper_mdp.io.bag import (
    BagWriter, chunk_storage, read_bag_presentations, read_presentations, TYPESTORE)
from bumper_mdp.io.errors import InputError
from bumper_mdp.io.presentations import dumps, write_jsonl
from bumper_mdp.mdp.operator import simulate
from conftest import NAMES


def string_cdr(text):
    from rosbags.typesys.stores.ros2_jazzy import std_msgs__msg__String as String
    return TYPESTORE.serialize_cdr(String(data=text), 'std_msgs/msg/String')


def test_bag_flush_puts_a_chunk_on_disk_and_fails_loudly_without_its_api(tmp_path):
    bag = BagWriter(tmp_path / 'b')
    mcap = tmp_path / 'b' / 'b.mcap'
    size = mcap.stat().st_size
    bag.write('/t', 'std_msgs/msg/String', b'\x00\x01\x00\x00\x02\x00\x00\x00a\x00', 1)
    bag.flush()
    assert mcap.stat().st_size > size  # on disk before the bag is closed
    bag.close()

    class Moved:
        storage = object()  # a rosbags release that renamed its internals
    with pytest.raises(RuntimeError, match='pinned in requirements.txt'):
        chunk_storage(Moved())


def test_presentations_recorded_in_a_bag_read_back_and_a_bad_one_is_named(tmp_path, table1):
    ps = simulate(table1, 3, 10, np.random.default_rng(0))
    bag = BagWriter(tmp_path / 'rec')
    for i, p in enumerate(ps):
        bag.write('/robot1/presentations', 'std_msgs/msg/String',
                  string_cdr(dumps(p, *NAMES, {'session': 's', 'index': i})), 10 * i + 1)
        if i == 1:
            bag.write('/robot1/presentations', 'std_msgs/msg/String',
                      string_cdr(json.dumps({'states': ['nowhere']})), 15)
    bag.write('/odom_like', 'std_msgs/msg/String', string_cdr('not a presentation'), 16)
    bag.close()
    for path in (tmp_path / 'rec', tmp_path / 'rec' / 'rec.mcap'):
        good, errors = read_bag_presentations(path, *NAMES)
        assert good == ps  # every good one, in order; the other topic is not read
        assert len(errors) == 1 and 'presentations#3' in errors[0] and 'decisions' in errors[0]
    # read_presentations tells a JSONL file from a bag by its name
    write_jsonl(tmp_path / 'p.jsonl', ps, *NAMES)
    assert read_presentations(tmp_path / 'p.jsonl', *NAMES)[0] == ps
    assert read_presentations(tmp_path / 'rec', *NAMES)[0] == ps


def test_what_is_no_bag_is_refused_naming_it(tmp_path):
    (tmp_path / 'empty').mkdir()
    with pytest.raises(InputError, match='not a readable rosbag2'):
        read_bag_presentations(tmp_path / 'empty', *NAMES)


def test_a_topic_is_offered_on_replay_with_the_qos_it_was_recorded_for(tmp_path):
    # ros2 bag play offered the bag's presentations volatile, and the learner's
    # transient-local subscription never matched: nothing reached it
    from rosbags.interfaces import QosDurability, QosReliability
    from rosbags.rosbag2 import Reader
    from bumper_mdp.io.bag import TopicQos
    bag = BagWriter(tmp_path / 'b')
    bag.write('/presentations', 'std_msgs/msg/String', string_cdr('{}'), 1,
              TopicQos(reliable=True, transient_local=True, depth=1000))
    bag.write('/odom_like', 'std_msgs/msg/String', string_cdr('x'), 2)
    bag.close()
    assert 'offered_qos_profiles' in (tmp_path / 'b' / 'metadata.yaml').read_text()
    with Reader(tmp_path / 'b') as reader:
        offered = {c.topic: c.ext.offered_qos_profiles for c in reader.connections}
    (qos,) = offered['/presentations']
    assert qos.durability == QosDurability.TRANSIENT_LOCAL and qos.depth == 1000
    assert qos.reliability == QosReliability.RELIABLE
    assert offered['/odom_like'] == []


def test_the_recorder_offers_its_topics_as_its_nodes_publish_them():
    from bumper_mdp.nodes.teleop_recorder import replay_qos
    assert replay_qos('presentations').transient_local  # as the learner subscribes
    assert replay_qos('cmd_vel_source').transient_local and \
        replay_qos('cmd_vel_source').depth == 1
    assert not replay_qos('bumper').transient_local and replay_qos('bumper').reliable
    assert not replay_qos('odom').transient_local
