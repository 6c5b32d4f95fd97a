"""The main job in the paper's setting (default teaching, shorter run) ends on (1,2)."""

import json
import os
import subprocess

import pytest

from bumper_mdp.app.cli import main as cli
from bumper_mdp.app.processes import node_executable
from conftest import ROOT, TABLE1

pytestmark = pytest.mark.ros


def test_demo_markov_world_learns_and_hot_swaps_the_optimum_and_a_rerun_starts_afresh(
        tmp_path):
    summary = tmp_path / 'summary.json'
    proc = subprocess.run(
        [node_executable('bumper-mdp'), 'demo',
         '--world', 'markov', '--model', str(TABLE1), '--run', '2',
         '--out', str(tmp_path / 'out'), '--summary', str(summary), '--timeout', '120'],
        cwd=ROOT, env=os.environ.copy(), capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    s = json.loads(summary.read_text())
    assert s['strategy_index'] == [1, 2] and s['true_strategy_index'] == [1, 2]
    assert s['strategy'] == ['back_turn_left', 'back_turn_right']
    assert s['executor_strategy_index'] == [1, 2]  # hot-swapped into the executor
    # phase 1 ends once the learner is confident, or at the default maximum of 12 (the
    # markov world's step payoffs are exact: one presentation can be enough)
    assert 1 <= s['presentations'] <= 12
    assert (s['phase1_ended'] == 'confident') == (s['confidence'] >= 0.95)
    assert f'phase 1 ended after {s["presentations"]} presentations' in proc.stdout
    # each presentation's line shows what the learner said after it: the last one of
    # phase 1 the confidence phase 1 ended with
    phase1 = proc.stdout.split('phase 1 ended')[0]
    lines = [line for line in phase1.splitlines() if line.strip().startswith('presentation ')]
    assert len(lines) == s['presentations'], phase1
    assert lines[-1].endswith(f'confidence {s["confidence"]:.3f}'), (lines[-1], s['confidence'])
    lo, hi = s['policy_mean_payoff_interval']
    assert lo <= s['policy_mean_payoff'] <= hi  # equal payoffs: an interval of width 0
    assert len(s['payoff_estimates']) == 2 and len(s['payoff_estimates'][0]) == 2
    # the learned policy beats the operator's random teaching, near the optimum 71.15
    assert s['policy_mean_payoff'] > s['operator_mean_payoff']
    assert 55.0 < s['policy_mean_payoff'] < 90.0
    assert 'phase 2: policy_executor drives with (1,2)' in proc.stdout
    # both drove through the mux, and the presentations say who decided
    assert s['decided_by'].get('teleop', 0) >= 30 and s['decided_by'].get('executor', 0) >= 30
    assert (tmp_path / 'out' / 'demo.jsonl').exists()
    assert (tmp_path / 'out' / 'demo' / 'metadata.yaml').exists()  # bag closed cleanly
    assert (tmp_path / 'out' / 'report.png').stat().st_size > 10_000
    # the figure is drawn again from the folder alone
    (tmp_path / 'out' / 'report.png').unlink()
    assert cli(['report', str(tmp_path / 'out')]) == 0
    assert (tmp_path / 'out' / 'report.png').exists()
    rerun_starts_afresh(tmp_path / 'out')


def rerun_starts_afresh(out):
    """
    Run a short demo right after another, in its folder: it teaches and resumes nothing.

    A rerun once resumed the first run's journal and ended phase 1 at once; a short
    run once ended before discovery had joined the recorder, the learner and the
    demo's monitor (the learner learned nothing, or the monitor heard the learner's
    confidence before any presentation).
    """
    proc = subprocess.run(
        [node_executable('bumper-mdp'), 'demo', '--world', 'markov', '--model',
         str(TABLE1), '--teach', '3', '--run', '1', '--bumps', '10', '--out', str(out),
         '--timeout', '120'],
        cwd=ROOT, env=os.environ.copy(), capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    s = json.loads((out / 'summary.json').read_text())
    assert s['presentations'] >= 1, proc.stdout
    # the learner's journal holds this run's presentations only, never the first run's
    # (a run this short may end before the learner's match with the recorder is
    # complete, so it may hold none)
    runs = {json.loads(line)['run'] for line in
            (out / 'learner_checkpoint.journal.jsonl').read_text().splitlines()}
    recorded = {json.loads(line)['run'] for line in (out / 'demo.jsonl').read_text()
                .splitlines()}
    assert len(recorded) == 1 and runs <= recorded


def test_demo_discover_hands_the_executor_turns_it_was_never_shown(tmp_path):
    summary = tmp_path / 'summary.json'
    proc = subprocess.run(
        [node_executable('bumper-mdp'), 'demo', '--discover', '--teach', '4', '--run', '3',
         '--bumps', '6', '--out', str(tmp_path / 'out'), '--summary', str(summary),
         '--timeout', '120'],
        cwd=ROOT, env=os.environ.copy(), capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    s = json.loads(summary.read_text())
    assert s['discover'] and s['world'] == 'room' and 1 <= s['presentations'] <= 4
    # phase 2 opens with the turns the executor runs, as it says on active_reactions
    phase2 = [line for line in proc.stdout.splitlines()
              if line.startswith('phase 2: policy_executor drives with (')]
    assert len(phase2) == 1 and 'left_bumper -> turn_' in phase2[0] and \
        'right_bumper -> turn_' in phase2[0], proc.stdout
    assert len(s['executor_reactions']) == 2 and \
        all(name.startswith('turn_') for name in s['executor_reactions'])
    assert s['decided_by']['executor'] >= 3 * 6 and s['policy_mean_payoff'] is not None
    assert (tmp_path / 'out' / 'report.png').stat().st_size > 10_000


def test_a_fleet_discovers_over_context_states_with_one_learner(tmp_path):
    """Two robots, states ``zone|short`` and ``zone|long``: every node names them alike."""
    summary = tmp_path / 'summary.json'
    proc = subprocess.run(
        [node_executable('bumper-mdp'), 'demo', '--discover', '--context', 'short_leg',
         '--robots', '2', '--teach', '2', '--run', '2', '--bumps', '6',
         '--out', str(tmp_path / 'out'), '--summary', str(summary), '--timeout', '120'],
        cwd=ROOT, env=os.environ.copy(), capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    s = json.loads(summary.read_text())
    assert s['context'] == 'short_leg' and len(s['executor_reactions']) == 4
    names = {'left_bumper|short', 'left_bumper|long', 'right_bumper|short',
             'right_bumper|long'}
    bumped = set()
    for robot in ('robot1', 'robot2'):
        lines = (tmp_path / 'out' / f'demo_{robot}.jsonl').read_text().splitlines()
        presentations = [json.loads(line) for line in lines]
        assert presentations and all(set(p['states']) <= names for p in presentations)
        bumped |= {state for p in presentations for state in p['states']}
    assert len(bumped) >= 3  # short and long legs both met
    phase2 = [line for line in proc.stdout.splitlines()
              if line.startswith('phase 2: policy_executor drives with (')]
    assert len(phase2) == 1 and 'left_bumper|long -> turn_' in phase2[0], proc.stdout
    assert s['decided_by']['executor'] >= 2 * 6


def test_demo_drift_option_changes_the_world_mid_run(tmp_path):
    summary = tmp_path / 'summary.json'
    proc = subprocess.run(
        [node_executable('bumper-mdp'), 'demo', '--world', 'markov', '--model', str(TABLE1),
         '--teach', '3', '--run', '2', '--bumps', '10', '--exploration', 'thompson',
         '--drift', str(ROOT / 'config' / 'paper_table1_swapped.yaml'), '--drift-at', '2',
         '--out', str(tmp_path / 'out'), '--summary', str(summary), '--timeout', '120'],
        cwd=ROOT, env=os.environ.copy(), capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    s = json.loads(summary.read_text())
    assert s['exploration'] == 'thompson' and s['drift_at'] == 2
    assert s['true_strategy_index'] == [1, 2]
    assert s['true_strategy_index_after_drift'] == [2, 1]
    assert 'the world changed to' in proc.stdout
    logs = ''.join(p.read_text() for p in (tmp_path / 'out' / 'logs').glob('base_sim*'))
    assert 'the world changed to' in logs and 'after 20 bumps' in logs


def test_demo_learns_with_laser_scan_virtual_bumpers(tmp_path):
    summary = tmp_path / 'summary.json'
    proc = subprocess.run(
        [node_executable('bumper-mdp'), 'demo', '--sensor', 'scan', '--teach', '2',
         '--run', '1', '--bumps', '3', '--out', str(tmp_path / 'out'),
         '--summary', str(summary), '--timeout', '120'],
        cwd=ROOT, env=os.environ.copy(), capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    s = json.loads(summary.read_text())
    assert s['sensor'] == 'scan' and s['presentations'] >= 2
    assert s['executor_strategy_index'] is not None and s['policy_mean_payoff'] > 0.0
    logs = tmp_path / 'out' / 'logs'
    assert 'zones: left_bumper' in ''.join(p.read_text() for p in logs.glob('scan_bumper*'))
    # every bump the recorder saw came from the scan: the base's contacts went elsewhere
    recorded = [json.loads(line) for line in (tmp_path / 'out' / 'demo.jsonl').open()]
    assert sum(len(p['decisions']) for p in recorded) >= 8


def test_a_fleet_of_two_robots_feeds_one_learner(tmp_path):
    summary = tmp_path / 'summary.json'
    out = tmp_path / 'out'
    proc = subprocess.run(
        [node_executable('bumper-mdp'), 'demo', '--world', 'markov', '--model', str(TABLE1),
         '--robots', '2', '--teach', '6', '--run', '1', '--bumps', '15', '--out', str(out),
         '--summary', str(summary), '--timeout', '120'],
        cwd=ROOT, env=os.environ.copy(), capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    s = json.loads(summary.read_text())
    assert [r['namespace'] for r in s['robots']] == ['/robot1', '/robot2']
    assert all(r['presentations'] >= 1 for r in s['robots'])
    # one strategy, hot-swapped into every robot's executor
    assert all(r['strategy_index'] == s['strategy_index'] for r in s['robots'])
    # every presentation learned exactly once, whichever robot recorded it
    journal = [json.loads(line) for line in
               (out / 'learner_checkpoint.journal.jsonl').read_text().splitlines()]
    ids = [(p['session'], p['run'], p['index']) for p in journal]
    assert len(ids) == len(set(ids)) and {p['session'] for p in journal} == {
        'demo_robot1', 'demo_robot2'}
    recorded = sum(len((out / f'demo_robot{i}.jsonl').read_text().splitlines())
                   for i in (1, 2))
    assert 6 <= len(ids) <= recorded


def test_a_demo_stopped_by_sigterm_stops_its_nodes_and_says_so(tmp_path):
    import select
    import signal
    import time
    proc = subprocess.Popen(
        [node_executable('bumper-mdp'), 'demo', '--world', 'markov', '--model', str(TABLE1),
         '--out', str(tmp_path / 'out'), '--timeout', '120'],
        cwd=ROOT, env=os.environ.copy(), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
        start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        seen = b''  # read as it comes, never waiting past the deadline for a line
        while b'phase 1:' not in seen and time.monotonic() < deadline:
            if select.select([proc.stdout], [], [], 0.5)[0]:
                chunk = os.read(proc.stdout.fileno(), 65536)
                if not chunk:
                    break  # the demo ended
                seen += chunk
        assert b'phase 1:' in seen, seen.decode(errors='replace')
        proc.send_signal(signal.SIGTERM)  # as `timeout` sends it, to the demo alone
        out, err = (b.decode() for b in proc.communicate(timeout=60))
    finally:
        if proc.poll() is None:  # a failure above: the demo must not outlive the test
            os.killpg(proc.pid, signal.SIGINT)
            proc.communicate(timeout=30)
    assert proc.returncode == 130, err
    assert 'Traceback' not in err and 'stopped; its nodes are stopped too' in err
    left = subprocess.run(['pgrep', '-f', str(tmp_path / 'out')], capture_output=True,
                          text=True, timeout=10).stdout.split()
    assert not left, f'nodes left running: {left}'
