"""The offline command line: solve, simulate, learn, closed-loop; errors exit 2."""

import json
import subprocess
import sys

import numpy as np
import pytest

from bumper_mdp.app.cli import main
from bumper_mdp.io.presentations import dumps, Presentation
from bumper_mdp.mdp.operator import simulate
from conftest import NAMES, TABLE1


def run_json(capsys, *argv):
    assert main(list(argv)) == 0
    return json.loads(capsys.readouterr().out)


@pytest.mark.parametrize('method', ['brute', 'policy-iteration'])
def test_solve_json(capsys, method):
    out = run_json(capsys, 'solve', str(TABLE1), '--method', method, '--json')
    assert out['strategy'] == ['back_turn_left', 'back_turn_right']
    assert out['strategy_index'] == [1, 2]
    assert out['mean_payoff'] == pytest.approx(71.148, abs=1e-3)
    if method == 'brute':
        assert len(out['strategies']) == 4


def test_simulate_then_learn(tmp_path, capsys):
    path = tmp_path / 'p.jsonl'
    assert main(['simulate', str(TABLE1), '--presentations', '50', '--steps', '30',
                 '--seed', '3', '--out', str(path), '--strategies', '1,1 2,2',
                 '--epsilon', '0.1']) == 0
    lines = path.read_text().splitlines()
    assert len(lines) == 50
    first = json.loads(lines[0])
    assert len(first['states']) == 31 and len(first['decisions']) == 30
    capsys.readouterr()
    out = run_json(capsys, 'learn', '--model', str(TABLE1), str(path), '--json')
    assert out['presentations'] == 50
    assert out['strategy_index'] == [1, 2]
    assert len(out['payoff_estimates']) == 2 and len(out['payoff_estimates'][0]) == 2
    assert len(out['transition_estimates'][1][1]) == 2


def test_learn_reports_bad_lines_and_uses_the_good(tmp_path, capsys):
    path = tmp_path / 'p.jsonl'
    main(['simulate', str(TABLE1), '--presentations', '10', '--out', str(path)])
    lines = path.read_text().splitlines()
    lines[3] = '{"states": ["left_bumper", "nowhere"], "decisions": ["back_turn_left"], ' \
               '"payoff": 3}'
    lines[6] = 'not json'
    path.write_text('\n'.join(lines) + '\n')
    capsys.readouterr()
    assert main(['learn', '--model', str(TABLE1), str(path), '--json']) == 0
    captured = capsys.readouterr()
    out, err = json.loads(captured.out), captured.err
    assert out['presentations'] == 8
    assert f'{path}:4: states[1]' in err and "'nowhere'" in err
    assert f'{path}:7: json' in err


def test_learn_drops_a_named_repeat_as_the_learner_node_does(tmp_path, capsys):
    """Two learners once wrote one journal twice over: its repeats are learned once."""
    path, twice = tmp_path / 'p.jsonl', tmp_path / 'twice.jsonl'
    main(['simulate', str(TABLE1), '--presentations', '12', '--out', str(path)])
    named = [json.dumps(dict(json.loads(line), session='s', run='r', index=n))
             for n, line in enumerate(path.read_text().splitlines())]
    path.write_text('\n'.join(named) + '\n')
    twice.write_text('\n'.join(named[:8] + named[4:] + named[:2]) + '\n')
    capsys.readouterr()
    results = []
    for f in (path, twice):
        assert main(['learn', '--model', str(TABLE1), str(f), '--json']) == 0
        results.append(json.loads(capsys.readouterr().out))
    assert results[1]['repeats'] == 6 and results[0]['repeats'] == 0
    assert results[1]['presentations'] == results[0]['presentations'] == 12
    assert results[1]['payoff_estimates'] == results[0]['payoff_estimates']


def test_drift_model_changes_the_payoffs(tmp_path, capsys):
    drift = tmp_path / 'drift.yaml'
    drift.write_text(TABLE1.read_text().replace('[[45, 79], [44, 31]]', '[[0, 0], [0, 0]]'))
    path = tmp_path / 'p.jsonl'
    main(['simulate', str(TABLE1), '--presentations', '20', '--strategies', '1,1',
          '--out', str(path), '--drift-model', str(drift), '--drift-at', '11'])
    payoffs = [json.loads(line)['payoff'] for line in path.read_text().splitlines()]
    assert all(v > 0 for v in payoffs[:10]) and all(v == 0 for v in payoffs[10:])


@pytest.mark.parametrize('argv, message', [
    (['solve', 'no/such.yaml'], 'no/such.yaml'),
    (['simulate', str(TABLE1), '--out', '/tmp/x.jsonl', '--strategies', '1,3'],
     'strategies'),
    (['simulate', str(TABLE1), '--out', '/tmp/x.jsonl', '--epsilon', '1.5'], 'epsilon'),
    (['learn', '--model', str(TABLE1), 'missing.jsonl'], 'missing.jsonl'),
    (['learn', '--model', str(TABLE1), str(TABLE1), '--forgetting', '0'], 'forgetting'),
])
def test_bad_input_is_one_line_and_exit_2(argv, message):
    proc = subprocess.run([sys.executable, '-m', 'bumper_mdp.app.cli'] + argv,
                          capture_output=True, text=True)
    assert proc.returncode == 2
    err = proc.stderr.strip()
    assert '\n' not in err and message in err and 'Traceback' not in err


@pytest.mark.parametrize('text, says', [
    ('P: ' + '[' * 100_000 + ']' * 100_000, 'nested deeper than'),
    (''.join('  ' * i + 'a:\n' for i in range(3000)) + '  ' * 3000 + 'b: 1\n',
     'nested deeper than'),
    ('a: &a [lol, lol, lol, lol, lol, lol, lol, lol, lol]\n'
     + ''.join(f'{n}: &{n} [' + ', '.join([f'*{p}'] * 9) + ']\n'
               for p, n in zip('abcdefgh', 'bcdefghi')) + 'P: *i\n', 'aliases')])
def test_a_hostile_yaml_file_is_one_clear_error_not_a_hang(tmp_path, capsys, text, says):
    path = tmp_path / 'm.yaml'
    path.write_text(text)
    assert main(['solve', str(path)]) == 2
    err = capsys.readouterr().err
    assert says in err and 'Traceback' not in err


def test_files_that_cannot_be_written_or_read_are_one_line_each(tmp_path, capsys):
    assert main(['simulate', str(TABLE1), '--presentations', '2',
                 '--out', '/proc/nonexistent/x.jsonl']) == 2
    assert '/proc/nonexistent/x.jsonl' in capsys.readouterr().err
    demo = tmp_path / 'demo'
    demo.mkdir()
    for summary, says in (('{}', 'model_file'), ('{"a":' * 3000 + '1' + '}' * 3000,
                                                 'summary.json')):
        (demo / 'summary.json').write_text(summary)
        assert main(['report', str(demo)]) == 2
        assert says in capsys.readouterr().err
    (demo / 'summary.json').write_text(json.dumps({'model_file': str(TABLE1),
                                                   'switch_time': 5.0}))
    (demo / 'demo.jsonl').write_text('{"states": [], "decisions": [], "payoff": 1}\n')
    assert main(['report', str(demo)]) == 2
    assert 'demo.jsonl:1: t_start' in capsys.readouterr().err


def test_learn_on_a_binary_file_warns_a_few_times_then_counts(tmp_path, capsys):
    path = tmp_path / 'noise.jsonl'
    path.write_bytes(bytes(range(256)) * 64 + b'\n'.join(b'x%d' % n for n in range(50)))
    assert main(['learn', '--model', str(TABLE1), str(path)]) == 2  # nothing valid in it
    err = capsys.readouterr().err.splitlines()
    assert len([line for line in err if line.startswith('warning: skipped')]) == 10
    assert any(line.startswith('warning: and ') and 'more lines skipped' in line
               for line in err)


def test_closed_loop_takes_a_model_too_large_to_enumerate(tmp_path, capsys):
    import numpy as np
    import yaml
    m, K = 40, 2
    rng = np.random.default_rng(1)
    P = rng.dirichlet(np.ones(m), size=(K, m))
    model = {'states': [f's{i}' for i in range(m)], 'decisions': ['a', 'b'],
             'P': P.tolist(), 'R': rng.uniform(0, 100, (K, m, m)).round(1).tolist()}
    path = tmp_path / 'big.yaml'
    path.write_text(yaml.safe_dump(model))
    assert main(['closed-loop', str(path), '--presentations', '6', '--steps', '50',
                 '--teach', '2', '--exploration', 'none', '--json']) == 0
    out = json.loads(capsys.readouterr().out)
    assert len(out['strategies']) == 6 and len(out['true_optimum'][0]) == m


def test_simulate_writes_step_payoffs_and_learn_says_what_it_learned_from(tmp_path, capsys):
    steps, totals = tmp_path / 'steps.jsonl', tmp_path / 'totals.jsonl'
    for path, extra in ((steps, []), (totals, ['--no-step-payoffs'])):
        assert main(['simulate', str(TABLE1), '--presentations', '6', '--steps', '10',
                     '--seed', '1', '--step-noise', '2.5', '--out', str(path)] + extra) == 0
    first = json.loads(steps.read_text().splitlines()[0])
    assert len(first['step_payoffs']) == 10
    assert abs(sum(first['step_payoffs']) - first['payoff']) < 1e-9
    assert 'step_payoffs' not in json.loads(totals.read_text().splitlines()[0])
    capsys.readouterr()
    for path, mode, learned in ((steps, 'use', (60, 0)), (steps, 'ignore', (0, 6)),
                                (totals, 'use', (0, 6))):
        out = run_json(capsys, 'learn', '--model', str(TABLE1), str(path), '--step-payoffs',
                       mode, '--json')
        assert (out['learned_steps'], out['learned_totals']) == learned
    with pytest.raises(SystemExit):
        main(['learn', '--model', str(TABLE1), str(steps), '--step-payoffs', 'some'])
    assert main(['simulate', str(TABLE1), '--out', str(steps), '--step-noise', 'nan']) == 2


def test_learn_on_overflowing_payoffs_prints_valid_json(tmp_path, capsys, table1):
    ps = simulate(table1, 20, 30, np.random.default_rng(5))
    path = tmp_path / 'p.jsonl'
    lines = [dumps(p, *NAMES) for p in ps]
    lines.insert(10, dumps(Presentation(ps[0].states, ps[0].decisions, 1.7e308), *NAMES))
    lines.insert(11, dumps(Presentation(ps[0].states, ps[0].decisions, -1.7e308), *NAMES))
    path.write_text('\n'.join(lines) + '\n')
    assert main(['learn', '--model', str(TABLE1), str(path), '--json']) == 0
    out = capsys.readouterr().out
    assert 'NaN' not in out and 'Infinity' not in out
    data = json.loads(out)
    assert data['strategy_index'] == [1, 2] and data['presentations'] >= 20


def test_learn_reports_binary_and_nested_lines_and_uses_the_good(tmp_path, capsys, table1):
    ps = simulate(table1, 6, 30, np.random.default_rng(6))
    path = tmp_path / 'p.jsonl'
    with open(path, 'wb') as f:
        for n, p in enumerate(ps):
            f.write(dumps(p, *NAMES).encode() + b'\n')
            if n == 1:
                f.write(b'\xff\xfe\x00binary\x89PNG\n')
            if n == 3:
                f.write(b'[' * 50000 + b']' * 50000 + b'\n')
    assert main(['learn', '--model', str(TABLE1), str(path), '--json']) == 0
    captured = capsys.readouterr()
    assert json.loads(captured.out)['presentations'] == 6
    assert f'{path}:3: encoding: not UTF-8' in captured.err
    assert f'{path}:6: json: nested too deeply' in captured.err
    assert 'Traceback' not in captured.err


def test_the_installed_command_can_start_spawned_workers():
    """
    The benchmarks' spawn pools run the command's file again in each child.

    As ``__mp_main__`` it must not run the command: unguarded, every child ran
    ``bumper-mdp`` again and ``bumper-mdp bench ties`` (or ``rooms``) died at once.
    """
    import runpy
    import shutil
    path = shutil.which('bumper-mdp')
    assert path is not None
    runpy.run_path(path, run_name='__mp_main__')  # raised SystemExit from argparse
