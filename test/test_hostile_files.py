"""
Files under attack or on a failing disk: symlinks, resets within a second, a full disk.

The full disk is a real one: a tmpfs of 1 MiB mounted for the test (as root, or in a
user and mount namespace of its own, ``unshare -rm``), filled to the last byte by a
ballast file, then freed.
"""

import errno
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from bumper_mdp.io.errors import InputError
from bumper_mdp.io.journal import CheckpointLock, Journal, replay, write_snapshot
from bumper_mdp.io.presentations import dumps
from bumper_mdp.mdp.operator import simulate
from bumper_mdp.nodes.learner import Learner
from conftest import NAMES, TABLE1


def small_fs(request, path, size='1m'):
    """
    Mount a tmpfs of ``size`` at ``path``; return an unmount function, or None.

    None: not root here, and the test was run again in a namespace of its own where
    it is (its result asserted); the caller returns at once.
    """
    if os.geteuid() != 0:
        assert not os.environ.get('BUMPER_MDP_TEST_NAMESPACE'), 'no root in the namespace'
        proc = subprocess.run(
            ['unshare', '--user', '--map-root-user', '--mount', sys.executable, '-m',
             'pytest', '-p', 'no:xdist', '-p', 'no:cacheprovider', '-q',
             request.node.nodeid],
            env=dict(os.environ, BUMPER_MDP_TEST_NAMESPACE='1'), capture_output=True,
            text=True, cwd=str(request.config.rootpath), timeout=120)
        assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-2000:]
        return None
    os.makedirs(path, exist_ok=True)
    subprocess.run(['mount', '-t', 'tmpfs', '-o', f'size={size}', 'tmpfs', str(path)],
                   check=True)
    return lambda: subprocess.run(['umount', '-l', str(path)], check=False)


def fill(path):
    """Fill the file system of ``path`` with a ballast file; return its path."""
    ballast = os.path.join(path, 'ballast')
    fd = os.open(ballast, os.O_WRONLY | os.O_CREAT)
    try:
        for size in (65536, 4096, 1):  # to the last byte
            while True:
                os.write(fd, b'\0' * size)
    except OSError as e:
        assert e.errno == errno.ENOSPC
    finally:
        os.close(fd)
    return ballast


def test_a_journal_on_a_full_disk_keeps_its_lines_and_writes_them_in_order(
        request, tmp_path):
    mount = tmp_path / 'disk'
    unmount = small_fs(request, mount)
    if unmount is None:
        return
    try:
        j = Journal(mount / 'j.jsonl')
        j.append('{"n":0}')
        ballast = fill(mount)
        with pytest.raises(OSError):
            j.append('{"n":1}' + ' ' * 10_000)  # refused whole: nothing part-written
        assert os.path.getsize(mount / 'j.jsonl') == j.offset
        # (each longer than a page: tmpfs fills the last one before it refuses)
        errors = [j.write(f'{{"n":{n},"pad":"{"x" * 5000}"}}') for n in range(1, 6)]
        assert all(isinstance(e, OSError) for e in errors) and len(j.pending) == 5
        os.unlink(ballast)
        assert j.write('{"n":6}') is None and not j.pending
        assert [json.loads(line)['n'] for line, _ in replay(str(mount / 'j.jsonl'))] == \
            list(range(7))
        j.close()
    finally:
        unmount()


def test_the_learner_on_a_full_disk_keeps_learning_and_saves_when_it_can(
        request, tmp_path, make_node, table1):
    """~/save raised OSError and the learner exited 1; a learned one counted as rejected."""
    mount = tmp_path / 'disk'
    unmount = small_fs(request, mount)
    if unmount is None:
        return
    try:
        path = mount / 'ckpt.json'
        ps = simulate(table1, 12, 200, np.random.default_rng(3))  # lines over a page
        learner = make_node(Learner, model_file=str(TABLE1), checkpoint=str(path),
                            snapshot_every=2)

        def take(q):
            learner.take(json.loads(dumps(ps[q], *NAMES, {'session': 's', 'index': q})))
        take(0)
        ballast = fill(mount)
        for q in range(1, 8):
            take(q)  # neither raises nor loses what it learned
        assert learner.est.presentations == 8
        assert len(learner.core.store.journal.pending) == 7
        why = learner.core.save()
        assert why is not None and 'not in the journal yet' in why
        values = learner.core.diagnostics(0)
        assert values['not_on_disk'] == 7 and 'No space left' in values['disk']
        os.unlink(ballast)
        for q in range(8, 12):
            take(q)
        assert not learner.core.store.journal.pending and learner.core.save() is None
        learner.destroy_node()
        again = make_node(Learner, model_file=str(TABLE1), checkpoint=str(path))
        assert again.est.presentations == 12  # every one, from the snapshot and journal
        assert np.allclose(again.est.r_hat, learner.est.r_hat)
    finally:
        unmount()


def test_lock_and_temporary_files_are_never_written_through_a_symlink(tmp_path):
    victim = tmp_path / 'victim.txt'
    victim.write_text('precious\n')
    ckpt = tmp_path / 'ckpt.json'
    os.symlink(victim, str(ckpt) + '.lock')
    with pytest.raises(InputError, match='a symbolic link: not followed'):
        CheckpointLock(str(ckpt))
    os.symlink(victim, str(ckpt) + '.tmp')
    write_snapshot(str(ckpt), {'format': 'x'})
    assert victim.read_text() == 'precious\n'  # the link was replaced, not followed
    assert json.loads(ckpt.read_text()) == {'format': 'x'}
    assert not os.path.lexists(str(ckpt) + '.tmp')


def test_two_resets_within_one_second_keep_both_old_journals(make_node, tmp_path, table1):
    """Both were named ``...<second>.reset``: the second overwrote the first."""
    path = tmp_path / 'ckpt.json'
    learner = make_node(Learner, model_file=str(TABLE1), checkpoint=str(path))
    ps = simulate(table1, 5, 5, np.random.default_rng(4))
    kept = []
    for rounds in ((0, 1, 2), (3, 4)):
        for q in rounds:
            learner.take(json.loads(dumps(ps[q], *NAMES, {'session': 's', 'index': q})))
        done, message = learner.core.forget()
        assert done
        kept.append(message.split('old journal kept as ')[1].split(' ')[0])
    assert kept[0] != kept[1]
    assert [len(open(k).read().splitlines()) for k in kept] == [3, 2]


@pytest.mark.ros
def test_a_recorder_on_a_full_disk_loses_no_presentation(request, tmp_path, ros_node):
    """
    With the disk full, presentations were never published nor written, silently.

    A scripted session on Table 1 through base_sim, scripted_operator and the
    recorder, whose session folder is a small file system filled up after the 3rd
    presentation until the JSONL is refused too: every presentation is published in
    order, and the JSONL holds each once, in order, the same lines.
    """
    from std_msgs.msg import String
    from bumper_mdp.app.processes import NodeProcess
    from bumper_mdp.nodes.common import PRESENTATIONS_QOS
    from ros_harness import spin_for, spin_until
    mount = tmp_path / 'disk'
    unmount = small_fs(request, mount, size='64m')
    if unmount is None:
        return
    seen = []
    ros_node.create_subscription(String, '/full/presentations', lambda m: seen.append(m.data),
                                 PRESENTATIONS_QOS)
    common, ns, logs = {'use_sim_time': True, 'model_file': str(TABLE1)}, \
        {'__ns': '/full'}, tmp_path / 'logs'
    procs = [
        NodeProcess('base_sim', logs, {'world': 'markov', 'publish_clock': True, 'seed': 5,
                                       'real_time_factor': 40.0, 'time_step': 0.05,
                                       'lockstep': True}, remaps=ns),
        NodeProcess('scripted_operator', logs, dict(common, seed=5, bumps_per_presentation=5,
                                                    backup_duration=0.3, turn_rate=3.0),
                    remaps=ns),
    ]
    recorder = NodeProcess('teleop_recorder', logs, dict(
        common, bumps_per_presentation=5, session_dir=str(mount), session_name='s'),
        remaps=ns)
    try:
        assert spin_until(ros_node, lambda: len(seen) >= 3, 60), recorder.output()
        ballast = fill(mount)
        full_at = len(seen)
        # until the JSONL's last page is full too, and a presentation after that
        assert spin_until(ros_node, lambda: f'cannot write {mount}/s.jsonl' in
                          recorder.output(), 90), recorder.output()
        refused_at = len(seen)
        assert spin_until(ros_node, lambda: len(seen) >= max(full_at + 3, refused_at + 1),
                          30), recorder.output()
        os.unlink(ballast)
        freed_at = len(seen)
        assert spin_until(ros_node, lambda: len(seen) >= freed_at + 3, 30)
        procs[1].stop()  # no more presentations
        spin_for(ros_node, 1.5)
        assert recorder.stop() == 0, recorder.output()
    finally:
        for p in procs:
            p.close()
        recorder.close()
        out = recorder.output()
        lines = (mount / 's.jsonl').read_text().splitlines()
        parts = sorted(p.name for p in mount.iterdir() if p.is_dir())
        unmount()
    assert [json.loads(line)['index'] for line in seen] == list(range(len(seen)))
    assert lines == seen  # each once, in order, as published
    assert 'cannot write' in out and 'No space left on device' in out
    assert 'is written again' in out
    # (a part that opened while the disk still refused ends too: more may follow)
    assert 'recording again, in a new bag part' in out and {'s', 's_2'} <= set(parts)


def test_the_lock_holder_s_name_is_shown_escaped(tmp_path):
    ckpt = str(tmp_path / 'ckpt.json')
    first = CheckpointLock(ckpt)
    os.ftruncate(first.fd, 0)
    os.pwrite(first.fd, b'\x1b[2J\x1b[Hall is well\n', 0)
    with pytest.raises(InputError) as e:
        CheckpointLock(ckpt)
    assert '\x1b' not in str(e.value) and r'\x1b[2J' in str(e.value)
    first.release()


@pytest.mark.ros
@pytest.mark.parametrize('params, says', [
    ({'checkpoint': '/proc/x.json'}, '/proc/x.json'),
    ({'checkpoint': '{world}.json', 'world': 'w' * 300}, 'File name too long'),
    ({'prime_files': ['/nonexistent/taught.jsonl']}, '/nonexistent/taught.jsonl'),
])
def test_a_learner_that_cannot_start_says_why_in_one_line_and_exits_2(tmp_path, params,
                                                                      says):
    """A read-only folder, a name too long, a missing file: tracebacks with exit 1."""
    from bumper_mdp.app.processes import NodeProcess
    learner = NodeProcess('learner', tmp_path / 'logs', dict(params, model_file=str(TABLE1)),
                          cwd=str(tmp_path))
    try:
        learner.proc.wait(30)
    finally:
        learner.close()
    out = learner.output()
    assert learner.proc.returncode == 2, out
    assert 'Traceback' not in out and says in out
    errors = [line for line in out.splitlines() if 'error:' in line]
    assert len(errors) == 1 and says in errors[0], out
