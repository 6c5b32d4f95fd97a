"""The package is laid out where colcon, ``ros2 run`` and ``ros2 launch`` expect it."""

import ast
import configparser
import os
from pathlib import Path
import sys
import xml.etree.ElementTree as ET

import pytest

from conftest import ROOT


def node_executables():
    """Return the node executables setup.py declares (its NODES), bumper-mdp aside."""
    tree = ast.parse((ROOT / 'setup.py').read_text())
    nodes = next(n for n in ast.walk(tree) if isinstance(n, ast.Assign) and
                 getattr(n.targets[0], 'id', '') == 'NODES')
    return tuple(ast.literal_eval(nodes.value))


NODES = node_executables()  # one home: setup.py


def test_package_xml_is_format_3_and_declares_every_interface_used():
    root = ET.parse(ROOT / 'package.xml').getroot()
    assert root.get('format') == '3' and root.findtext('name') == 'bumper_mdp'
    assert root.find('export/build_type').text == 'ament_python'
    exec_deps = {e.text for e in root.findall('exec_depend')}
    test_deps = {e.text for e in root.findall('test_depend')}
    assert {'ament_flake8', 'ament_pep257', 'python3-pytest'} <= test_deps
    assert {'rclpy', 'python3-numpy', 'python3-scipy'} <= exec_deps
    used = set()
    for path in (ROOT / 'bumper_mdp').rglob('*.py'):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module:
                top = node.module.split('.')[0]
                if top.endswith(('_msgs', '_srvs', '_interfaces')) or top == 'rclpy':
                    used.add(top)
    assert used and used <= exec_deps, used - exec_deps


def imported_modules(path):
    """Top-level names of every module a file imports (at any depth of its code)."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name.split('.')[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and not node.level:
            out.add(node.module.split('.')[0])
    return out


#: The rosdep keys of the third-party Python modules the package and its tests import
#: (None: no rosdep key, pip only: the README's ROS install says so).
ROSDEP_KEYS = {'numpy': 'python3-numpy', 'scipy': 'python3-scipy', 'yaml': 'python3-yaml',
               'matplotlib': 'python3-matplotlib', 'hypothesis': 'python3-hypothesis',
               'pytest': 'python3-pytest', 'mypy': 'python3-mypy',
               'rosbags': 'python3-rosbags-pip', 'mcap': None, 'mujoco': None}


def test_package_xml_declares_every_python_module_imported():
    root = ET.parse(ROOT / 'package.xml').getroot()
    exec_deps = {e.text for e in root.findall('exec_depend')}
    test_deps = {e.text for e in root.findall('test_depend')}
    # pytest.ini's timeout is pytest-timeout's: colcon test needs the plugin too
    assert 'python3-pytest-timeout' in test_deps
    pip_line = next(line for line in (ROOT / 'README.md').read_text().splitlines()
                    if line.startswith('pip install '))
    for folder, declared in (('bumper_mdp', exec_deps), ('test', exec_deps | test_deps)):
        for path in (ROOT / folder).rglob('*.py'):
            used = {m for m in imported_modules(path) if m in ROSDEP_KEYS}
            keys = {ROSDEP_KEYS[m] for m in used} - {None}
            assert keys <= declared, (path, keys - declared)
            pip_only = {m for m in used if ROSDEP_KEYS[m] is None}
            assert all(m in pip_line.split('#')[0].split() for m in pip_only), (path, pip_line)


VENV_PREFIX = (Path(sys.prefix) / 'share' / 'ament_index' / 'resource_index' / 'packages' /
               'bumper_mdp').is_file()
NOT_THE_VENV = ('run from a ROS install: the package is not installed in this '
                "interpreter's prefix (scripts/setup-venv.sh makes the venv one)")


@pytest.mark.skipif(not VENV_PREFIX, reason=NOT_THE_VENV)
def test_a_command_called_by_its_path_with_nothing_sourced_finds_what_it_ships(tmp_path):
    """``.venv/bin/bumper-mdp reproduce-paper`` with AMENT_PREFIX_PATH unset."""
    import subprocess
    exe = Path(sys.prefix) / 'bin' / 'bumper-mdp'
    env = {k: v for k, v in os.environ.items() if k != 'AMENT_PREFIX_PATH'}
    run = subprocess.run([str(exe), 'reproduce-paper', '--out', 'out', '--seed', '2'],
                         cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]
    assert (tmp_path / 'out').is_dir() and any((tmp_path / 'out').iterdir())


#: The package's folders, lowest first: a module imports from its own folder and the
#: ones before it only (app and bench, the top, use each other).
LAYERS = (('io',), ('mdp',), ('robot',), ('sim',), ('nodes',), ('app', 'bench'))
#: The folders that never import ROS middleware.
ROS_FREE = ('io', 'mdp', 'robot', 'sim')


def package_imports(path):
    """Return the package's folders (``io``, ``mdp``...) a file imports from."""
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        names = ([a.name for a in node.names] if isinstance(node, ast.Import) else
                 [node.module] if isinstance(node, ast.ImportFrom) and node.module else [])
        out |= {n.split('.')[1] for n in names if n.startswith('bumper_mdp.')}
    return out


def test_every_module_lives_in_a_layer_and_imports_only_layers_below_it():
    below = set()
    allowed = {}
    for layer in LAYERS:
        below |= set(layer)
        allowed.update({folder: set(below) for folder in layer})
    modules = sorted((ROOT / 'bumper_mdp').rglob('*.py'))
    loose = [p.name for p in modules if p.parent.name == 'bumper_mdp' and
             p.name != '__init__.py']
    assert not loose, f'modules outside a folder: {loose}'
    for path in modules:
        folder = path.parent.name
        if folder == 'bumper_mdp':
            continue
        assert folder in allowed, f'{path}: {folder}/ is in no layer'
        up = package_imports(path) - allowed[folder]
        assert not up, f'{path.relative_to(ROOT)} imports from {sorted(up)}, a layer above'


def test_the_ros_free_layers_never_import_ros():
    for sub in ROS_FREE:
        for path in (ROOT / 'bumper_mdp' / sub).rglob('*.py'):
            ros = {m for m in imported_modules(path)
                   if m in ('rclpy', 'launch', 'launch_ros') or
                   m.endswith(('_msgs', '_srvs', '_interfaces'))}
            assert not ros, (path, ros)


def test_scripts_go_to_lib_bumper_mdp():
    cfg = configparser.ConfigParser()
    cfg.read(ROOT / 'setup.cfg')
    assert cfg['develop']['script_dir'] == '$base/lib/bumper_mdp'
    assert cfg['install']['install_scripts'] == '$base/lib/bumper_mdp'
    assert (ROOT / 'resource' / 'bumper_mdp').exists()


@pytest.mark.skipif(not VENV_PREFIX, reason=NOT_THE_VENV)
def test_venv_is_an_ament_prefix_with_the_node_executables(monkeypatch):
    from ament_index_python.packages import get_package_prefix, get_package_share_directory
    monkeypatch.setenv('AMENT_PREFIX_PATH', sys.prefix)
    prefix = get_package_prefix('bumper_mdp')
    share = get_package_share_directory('bumper_mdp')
    assert os.path.exists(os.path.join(share, 'package.xml'))
    assert os.path.exists(os.path.join(share, 'launch', 'bumper_mdp.launch.py'))
    assert os.path.exists(os.path.join(share, 'config', 'paper_table1.yaml'))
    for name in NODES + ('bumper-mdp',):
        exe = os.path.join(prefix, 'lib', 'bumper_mdp', name)
        assert os.access(exe, os.X_OK), exe


def test_parameter_file_sections_are_ros_parameters():
    import yaml
    data = yaml.safe_load((ROOT / 'config' / 'bumper_mdp.yaml').read_text())
    assert set(data) == {'/**'} | {f'/**/{n}' for n in NODES if n != 'keyboard_teleop'}
    assert all(set(v) == {'ros__parameters'} for v in data.values())


def module_imports(path):
    """
    Return the package's modules a file imports, at its top or inside a function.

    ``from bumper_mdp.bench import learning`` is the module ``bumper_mdp.bench.learning``;
    a name that is no module is its package's ``__init__``. Imports for the type
    checker alone (``if TYPE_CHECKING:``) are never run, and left out.
    """
    out = set()
    tree = ast.parse(path.read_text())
    typing_only = {id(n) for block in ast.walk(tree) if isinstance(block, ast.If) and
                   isinstance(block.test, ast.Name) and block.test.id == 'TYPE_CHECKING'
                   for n in ast.walk(block)}
    for node in ast.walk(tree):
        if id(node) in typing_only:
            continue
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [f'{node.module}.{a.name}' for a in node.names] + [node.module]
        else:
            continue
        for name in names:
            if name.startswith('bumper_mdp.'):
                file = ROOT / (name.replace('.', '/') + '.py')
                if file.is_file():
                    out.add(name)
                elif (ROOT / name.replace('.', '/') / '__init__.py').is_file() and \
                        not any(f'{name}.' in n for n in out):
                    out.add(name)
    return out


def test_no_module_imports_itself_through_others():
    """``cli`` imported ``bench``, whose ``fleet`` and ``horizon`` imported ``cli`` again."""
    graph = {}
    for path in sorted((ROOT / 'bumper_mdp').rglob('*.py')):
        parts = path.relative_to(ROOT).with_suffix('').parts
        name = '.'.join(parts[:-1] if parts[-1] == '__init__' else parts)
        graph[name] = module_imports(path) - {name}
    # each module's reach; a cycle is a module that reaches itself
    cycles = []
    for start in graph:
        seen, todo = set(), list(graph[start])
        while todo:
            m = todo.pop()
            if m == start:
                cycles.append(start)
                break
            if m not in seen:
                seen.add(m)
                todo.extend(graph.get(m, ()))
    assert not cycles, cycles


def test_no_module_branches_on_a_payoff_kind_s_name():
    """What a kind measures and its rules are asked of PAYOFF_KINDS, never of its name."""
    import re
    from bumper_mdp.io.presentations import PAYOFF_KINDS
    names = '|'.join(PAYOFF_KINDS)
    branch = re.compile(rf"[=!]=\s*'({names})'|'({names})'\s*[=!]=|in \(\s*'({names})'")
    found = [f'{path.relative_to(ROOT)}:{n}' for path in (ROOT / 'bumper_mdp').rglob('*.py')
             for n, line in enumerate(path.read_text().splitlines(), 1) if branch.search(line)]
    assert not found, found


def test_every_module_has_tests_of_its_name_or_names_them():
    """A reader finds a module's tests: test_<name>[_ros].py, or its docstring says."""
    import re
    missing = []
    for path in sorted((ROOT / 'bumper_mdp').rglob('*.py')):
        if path.name == '__init__.py':
            continue
        names = {f'test_{path.stem}.py', f'test_{path.stem}_ros.py',
                 f'test_{path.parent.name}_{path.stem}.py'}
        if any((ROOT / 'test' / n).is_file() for n in names):
            continue
        doc = ast.get_docstring(ast.parse(path.read_text())) or ''
        named = re.findall(r'test_\w+\.py', doc)
        if not (named and all((ROOT / 'test' / n).is_file() for n in named)) and \
                'No test of its own' not in doc:
            missing.append(str(path.relative_to(ROOT)))
    assert not missing, missing
