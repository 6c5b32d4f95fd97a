"""
The recorder node in-process (``make_node``): restarts on its session lose nothing.

A recorder restarted on its session goes on, hands a learner what it missed, records
only what it took, and knows how far behind the learner is.
"""

import time

import numpy as np

from bumper_mdp.io.presentations import dumps
from bumper_mdp.mdp.model import load_model
from bumper_mdp.mdp.operator import simulate
from bumper_mdp.nodes.common import rejected
from bumper_mdp.nodes.learner import Learner
from bumper_mdp.nodes.teleop_recorder import TeleopRecorder
from conftest import NAMES, TABLE1


def test_recorder_restarted_on_its_session_goes_on(make_node, tmp_path):
    first = make_node(TeleopRecorder, session_dir=str(tmp_path), session_name='s')
    (tmp_path / 's.jsonl').write_text(
        '{"states":["left_bumper","right_bumper"],"decisions":["back_turn_left"],'
        '"payoff":1.0,"session":"s","index":0}\n'
        '{"states":["left_bumper","right_bumper"],"decisions":["back_turn_left"],'
        '"payoff":1.0,"session":"s","index":1}\n')
    first.destroy_node()
    second = make_node(TeleopRecorder, session_dir=str(tmp_path), session_name='s')
    assert second.cutter.count == 2  # its next presentation is index 2
    assert (tmp_path / 's_2').is_dir() and second.bag.path == str(tmp_path / 's_2')
    assert second.run_id != first.run_id
    # it has bumped both already: the screen said "not bumped yet" of them after a resume
    assert second.status['seen'] == ['left_bumper', 'right_bumper']


def test_a_restarted_recorder_hands_a_learner_what_it_missed(make_node, tmp_path):
    """The recorder died while the learner was down: its file reaches the learner."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter
    lines = [dumps(p, *NAMES, {'session': 's', 'run': 'old', 'index': n,
                               'payoff_kind': 'useful_path'})
             for n, p in enumerate(simulate(load_model(TABLE1), 3, 5,
                                            np.random.default_rng(1)))]
    (tmp_path / 's.jsonl').write_text('\n'.join(lines + ['{"session": "other"}', '']))
    recorder = make_node(TeleopRecorder, session_dir=str(tmp_path), session_name='s')
    learner = Learner(context=recorder.context, namespace=recorder.get_namespace(),
                      parameter_overrides=[Parameter('model_file', value=str(TABLE1))])
    executor = SingleThreadedExecutor(context=recorder.context)
    for node in (recorder, learner):
        executor.add_node(node)
    try:
        deadline = time.monotonic() + 10.0
        while learner.est.presentations < 3 and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        assert learner.est.presentations == 3  # the file's, and only this session's
        assert recorder.cutter.count == 3
    finally:
        executor.shutdown()
        learner.destroy_node()
    assert rclpy.ok(context=recorder.context)


def test_the_recorder_records_only_what_it_took(make_node, tmp_path):
    """Refused bumps and sources (a 1 MB frame_id or name) never grow the bag."""
    from std_msgs.msg import Header, String
    from nav_msgs.msg import Odometry
    rec = make_node(TeleopRecorder, session_dir=str(tmp_path), session_name='s')
    handlers = {s.topic_name.rsplit('/', 1)[1]: s.callback for s in rec.subscriptions}
    huge = 'x' * 1_000_000
    for n in range(20):
        handlers['bumper'](Header(frame_id=huge))
        handlers['cmd_vel_source'](String(data=huge))
        handlers['odom'](Odometry(child_frame_id=huge))
    future = Header(frame_id='left_bumper')
    future.stamp.sec = int(rec.get_clock().now().nanoseconds * 1e-9) + 10**6  # never in
    handlers['bumper'](future)
    assert rejected(rec)['bumper'] == 21 and rejected(rec)['cmd_vel_source'] == 20
    assert rejected(rec)['odom'] == 20 and not rec.cutter._waiting
    rec.bag.flush()
    assert (tmp_path / 's' / 's.mcap').stat().st_size < 100_000


def test_the_recorder_knows_how_far_behind_the_learner_is(make_node, tmp_path):
    """The learner acknowledges per source; the recorder's status says what is missing."""
    import json as json_
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter
    from bumper_mdp.robot.recording import Finished
    recorder = make_node(TeleopRecorder, session_dir='', session_name='s')
    status = []
    recorder.status_pub.publish = lambda m: status.append(json_.loads(m.data))
    ps = simulate(load_model(TABLE1), 5, 5, np.random.default_rng(2))
    executor = SingleThreadedExecutor(context=recorder.context)
    executor.add_node(recorder)

    def finish(n):
        for p in ps[recorder.published:recorder.published + n]:
            recorder.cutter.finished.append(Finished(p, 0.0, 1.0, recorder.cutter.count))
            recorder.cutter.count += 1
        recorder.flush()

    def spin_until(done):
        deadline = time.monotonic() + 10.0
        while not done() and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        return done()
    finish(3)
    assert recorder.learner_behind is None  # no learner heard yet: not a guess
    learner = Learner(context=recorder.context, namespace=recorder.get_namespace(),
                      parameter_overrides=[Parameter('model_file', value=str(TABLE1)),
                                           Parameter('publish_period', value=0.0)])
    executor.add_node(learner)
    try:
        assert spin_until(lambda: recorder.learner_behind == 0), recorder.acknowledged
        assert status[-1]['learner_behind'] == 0
    finally:
        executor.remove_node(learner)
        learner.destroy_node()
    finish(2)  # the learner is gone: these two are not acknowledged
    assert recorder.learner_behind == 2 and status[-1]['learner_behind'] == 2
    executor.shutdown()


def test_a_recorder_stopped_while_a_score_is_owed_says_what_it_did_not_keep(
        make_node, tmp_path, capfd):
    """It was lost without a word (a quit at the score prompt, in a by-hand session)."""
    from test_recording import Drive
    recorder = make_node(TeleopRecorder, session_dir=str(tmp_path), session_name='s',
                         payoff='operator_score', bumps_per_presentation=2)
    d = Drive(recorder.cutter)
    d.bump('left_bumper')
    for state in ('right_bumper', 'left_bumper'):
        d.leg(state)
    assert recorder.cutter.waiting_for_score
    recorder.destroy_node()
    err = capfd.readouterr().err
    assert '1 presentation(s) not kept: stopped while waiting for the score ' \
        '(decisions: 2)' in err, err
    assert not (tmp_path / 's.jsonl').read_text().strip()  # and indeed none was written


def test_what_a_stopping_recorder_says_after_the_shutdown_reaches_the_log_cleanly(
        make_node, tmp_path, capfd):
    """
    Once the context is down it says so on stderr, not through the logger.

    Through the logger, every teach stop ended the recorder's log with rcl's
    'Failed to publish log message to rosout' (the teach test reads that log).
    """
    from test_recording import Drive
    recorder = make_node(TeleopRecorder, session_dir=str(tmp_path), session_name='s',
                         bumps_per_presentation=8)
    d = Drive(recorder.cutter)
    d.bump('left_bumper')
    d.leg('right_bumper')  # one decision whose next bump came: kept as quit
    recorder.context.try_shutdown()  # as ros2 launch and teach stop a node
    recorder.destroy_node()
    err = capfd.readouterr().err
    assert 'info: the presentation in progress was written, not published' in err, err
    assert 'Failed to publish log message to rosout' not in err, err
    assert '"ended_by":"quit"' in (tmp_path / 's.jsonl').read_text()
