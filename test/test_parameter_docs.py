"""The parameter tables of docs/interfaces.md hold every parameter the nodes declare."""

import io
import math
import re

import pytest

from bumper_mdp.nodes.base_sim import BaseSim
from bumper_mdp.nodes.cmd_vel_mux import CmdVelMux
from bumper_mdp.nodes.keyboard_teleop import KeyboardTeleop
from bumper_mdp.nodes.learner import Learner
from bumper_mdp.nodes.policy_executor import PolicyExecutor
from bumper_mdp.nodes.scan_bumper import ScanBumper
from bumper_mdp.nodes.scripted_operator import ScriptedOperatorNode
from bumper_mdp.nodes.teleop_recorder import TeleopRecorder
from conftest import ROOT

#: rclpy's own parameters, on every node.
RCLPY = {'use_sim_time', 'start_type_description_service'}
NODES = {'base_sim': (BaseSim, {}), 'cmd_vel_mux': (CmdVelMux, {}),
         'keyboard_teleop': (lambda **kw: KeyboardTeleop(stream=io.StringIO(), **kw), {}),
         'learner': (Learner, {}), 'policy_executor': (PolicyExecutor, {}),
         'scan_bumper': (ScanBumper, {}), 'scripted_operator': (ScriptedOperatorNode, {}),
         'teleop_recorder': (TeleopRecorder, {'session_dir': ''})}


def documented():
    """Per table row: (node named, or None, names as patterns, whether *runtime*)."""
    return [row[:3] for row in table_rows()]


def table_rows():
    """Per table row: (node or None, name patterns, whether *runtime*, default cell)."""
    text = (ROOT / 'docs' / 'interfaces.md').read_text()
    section = text[text.index('\n## Parameters'):]
    section = section[:section.index('\n## ', 5)]
    rows, node = [], None
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip('|').split('|')]
        if not line.startswith('|') or re.fullmatch(r'[-| ]+', line) or cells[0] in (
                'node', 'parameter'):
            continue
        if len(cells) == 4:  # | node | names | default | what |
            node = cells[0] or node
            names_cell, default, what = cells[1], cells[2], cells[3]
        else:                # | names | default | what |: shared by several nodes
            node, names_cell, default, what = None, cells[0], cells[1], cells[-1]
        names, prefix = [], ''
        for name in re.findall(r'`([^`]+)`', names_cell):
            if name.startswith('.'):
                name = prefix + name
            prefix = name.rsplit('.', 1)[0] if '.' in name else ''
            names.append(re.compile(re.escape(name).replace(re.escape('<name>'), r'[^.]+')))
        rows.append((node, names, what.startswith('*runtime*'), default))
    return rows


def shown_value(text):
    """Read a default as the tables write it: 0.25, true, '', π/2, [π/2, −π/2], a name."""
    text = text.strip().replace('−', '-')
    if text == "''":
        return ''
    if text == 'unset':
        return None
    if text in ('true', 'false'):
        return text == 'true'
    if text.startswith('[') and text.endswith(']'):
        return [shown_value(v) for v in text[1:-1].split(', ')]
    number = text.replace(',', '')
    if re.fullmatch(r'-?(\d+(\.\d*)?|π(/\d+)?|\d+π)', number):
        if 'π' in number:
            sign = -1.0 if number.startswith('-') else 1.0
            parts = number.lstrip('-').split('/')
            return sign * math.pi / (float(parts[1]) if len(parts) == 2 else 1.0)
        return float(number) if '.' in number else int(number)
    return text


def same(declared, shown):
    """Whether a declared default is the one the table shows."""
    if isinstance(declared, (list, tuple)):
        return isinstance(shown, list) and len(declared) == len(shown) and all(
            same(d, s) for d, s in zip(declared, shown))
    if isinstance(declared, bool) or isinstance(shown, bool):
        return declared is shown
    if isinstance(declared, (int, float)) and isinstance(shown, (int, float)):
        return math.isclose(declared, shown, rel_tol=1e-9, abs_tol=1e-12)
    return declared == shown


def test_every_declared_parameter_is_documented_and_every_documented_one_declared(
        make_node):
    rows = documented()
    shared = [p for node, names, _ in rows if node is None for p in names]
    prose = (ROOT / 'docs' / 'interfaces.md').read_text().split('\n## Parameters')[1]
    declared = {}
    for name, (cls, params) in NODES.items():
        node = make_node(cls, **params)
        declared[name] = {p: node.describe_parameter(p).read_only
                          for p in node._parameters if p not in RCLPY}
    for name, params in declared.items():
        own = [p for node, names, _ in rows if node == name for p in names]
        for p in params:
            assert any(d.fullmatch(p) for d in own + shared) or f'`{p}`' in prose, \
                f'{name}: {p} is declared but not in docs/interfaces.md'
        for d in own:
            assert any(d.fullmatch(p) for p in params), \
                f'{name}: docs/interfaces.md lists {d.pattern}, which it does not declare'
    for node, names, runtime in rows:
        if node is not None and len(names) == 1 and node in declared:
            (d,) = names
            (p,) = [p for p in declared[node] if d.fullmatch(p)] or [None]
            if p is not None:
                assert (not declared[node][p]) == runtime, \
                    f'{node}: {p} is {"writable" if runtime else "read-only"} by the docs'


def test_the_tables_show_the_defaults_the_nodes_declare(make_node):
    values = {}
    for name, (cls, params) in NODES.items():
        node = make_node(cls, **params)
        values[name] = {p: node.get_parameter_or(p).value for p in node._parameters
                        if p not in params}  # what the test set is no default
    checked = 0
    for node, names, _, cell in table_rows():
        literal = [d.pattern.replace('\\', '') for d in names if '<name>' not in d.pattern and
                   '[^.]' not in d.pattern]
        if not cell or len(literal) != len(names):
            continue
        parts = [cell] if len(names) == 1 else cell.split(', ')
        if len(parts) != len(names):
            continue
        for p, part in zip(literal, parts):
            shown = shown_value(part)
            for owner in [node] if node else [n for n in values if p in values[n]]:
                if p in values.get(owner, {}):
                    assert same(values[owner][p], shown), \
                        f'{owner}: {p} defaults to {values[owner][p]!r}, docs say {part!r}'
                    checked += 1
    assert checked > 60  # the tables are read, not skipped


@pytest.mark.parametrize('node', sorted(NODES))
def test_each_node_has_a_row_in_the_parameter_tables(node):
    assert node in {n for n, _, _ in documented()}
