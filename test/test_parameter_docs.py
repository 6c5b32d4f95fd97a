"""The parameter tables of docs/interfaces.md hold every parameter the nodes declare."""

import io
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
            names_cell, what = cells[1], cells[3]
        else:                # | names | default | what |: shared by several nodes
            node, names_cell, what = None, cells[0], cells[-1]
        names, prefix = [], ''
        for name in re.findall(r'`([^`]+)`', names_cell):
            if name.startswith('.'):
                name = prefix + name
            prefix = name.rsplit('.', 1)[0] if '.' in name else ''
            names.append(re.compile(re.escape(name).replace(re.escape('<name>'), r'[^.]+')))
        rows.append((node, names, what.startswith('*runtime*')))
    return rows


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


@pytest.mark.parametrize('node', sorted(NODES))
def test_each_node_has_a_row_in_the_parameter_tables(node):
    assert node in {n for n, _, _ in documented()}
