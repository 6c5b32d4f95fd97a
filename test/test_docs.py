"""The docs a newcomer reads first: short README, reference in docs/, links that resolve."""

import ast
import re
import subprocess
import xml.etree.ElementTree as ET

from conftest import ROOT

DOCS = ['README.md', 'docs/interfaces.md', 'docs/method.md', 'docs/benchmarks.md',
        'docs/teaching-by-hand.md']


def test_readme_is_short_and_points_to_the_reference():
    text = (ROOT / 'README.md').read_text()
    assert len(text.splitlines()) <= 160
    assert '```mermaid' in text
    for doc in DOCS[1:]:
        assert f']({doc}' in text, doc


def readme_layout():
    """Return the README's layout: {folder: the module files it names there}."""
    text = (ROOT / 'README.md').read_text()
    block = text.split('## Layout', 1)[1].split('```')[1]
    layout, folder = {}, None
    for line in block.splitlines():
        start = re.match(r'bumper_mdp/(\w+)/', line)
        if start:
            folder = start.group(1)
            layout[folder] = set()
        elif not line.startswith(' '):
            folder = None
        if folder:
            layout[folder] |= set(re.findall(r'\b(\w+\.py)\b', line))
    return layout


def test_the_readme_layout_names_every_module_where_it_is():
    layout = readme_layout()
    package = ROOT / 'bumper_mdp'
    folders = {p.name for p in package.iterdir() if (p / '__init__.py').exists()}
    assert set(layout) == folders
    # "one module per node": the node modules are the README's table of executables
    nodes = re.findall(r'^\| `(\w+)` \|', (ROOT / 'README.md').read_text(), re.M)
    layout['nodes'] |= {f'{name}.py' for name in nodes}
    for folder, named in layout.items():
        modules = {p.name for p in (package / folder).glob('*.py')} - {'__init__.py'}
        assert named == modules, (folder, 'not in the README', sorted(modules - named),
                                  'no such module', sorted(named - modules))


def test_relative_links_resolve():
    for doc in DOCS:
        path = ROOT / doc
        for target in re.findall(r'\]\(([^)#:]+)(?:#[^)]*)?\)', path.read_text()):
            assert (path.parent / target).exists(), (doc, target)


def test_nothing_points_outside_the_repository():
    tracked = subprocess.run(['git', 'grep', '-l', r'\.\./shared'], cwd=ROOT,
                             capture_output=True, text=True).stdout.split()
    assert tracked == []


def test_license_file_is_the_one_package_xml_names():
    license_name = ET.parse(ROOT / 'package.xml').getroot().findtext('license')
    assert license_name == 'Apache-2.0'
    assert 'Apache License' in (ROOT / 'LICENSE').read_text()[:200]


def test_every_launch_argument_is_described_in_the_launch_file_and_the_docs():
    tree = ast.parse((ROOT / 'launch' / 'bumper_mdp.launch.py').read_text())
    table = next(n.value for n in tree.body if isinstance(n, ast.Assign) and
                 getattr(n.targets[0], 'id', '') == 'ARGUMENTS')
    # (name, default, description, choices), each declared; the choices may be computed
    args = [(ast.literal_eval(t.elts[0]), None, ast.literal_eval(t.elts[2]), None)
            for t in table.elts]
    interfaces = (ROOT / 'docs' / 'interfaces.md').read_text()
    assert len(args) >= 6
    for name, _, description, _ in args:
        assert len(description) > 10, name
        assert f'| `{name}` |' in interfaces, name


def test_the_worked_examples_of_extending_run(monkeypatch):
    """Every Python block of docs/extending.md, in order, as one reader would type them."""
    from bumper_mdp.app import run_spec
    from bumper_mdp.io import presentations
    from bumper_mdp.mdp import context
    from bumper_mdp.sim import worlds
    for registry in (worlds.WORLDS, presentations.PAYOFF_KINDS, run_spec.ROBOT_SENSORS,
                     context.CONTEXT_KINDS):
        for key, value in list(registry.items()):  # put back as they were afterwards
            monkeypatch.setitem(registry, key, value)
    text = (ROOT / 'docs' / 'extending.md').read_text()
    blocks = re.findall(r'```python\n(.*?)```', text, re.S)
    assert len(blocks) >= 9
    added = {'slippery': worlds.WORLDS, 'stars': presentations.PAYOFF_KINDS,
             'bitmask': run_spec.ROBOT_SENSORS, 'leg4': context.CONTEXT_KINDS}
    namespace = {}
    try:
        for block in blocks:
            exec(compile(block, 'docs/extending.md', 'exec'), namespace)
        assert all(name in registry for name, registry in added.items())
    finally:
        for name, registry in added.items():
            registry.pop(name, None)
