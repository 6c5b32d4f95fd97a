"""
``ros2 param dump`` and loading the dump back, over DDS, as ros2param does it.

ros2cli is not on PyPI, so the dump is made as ``ros2 param dump`` makes it: every
name from ``list_parameters``, their values from ``get_parameters`` in one request,
nested by the dots of the names into ``{<node>: {ros__parameters: ...}}``. A node
started on that file must hold the same values.
"""

import pytest
import yaml

from ros_harness import call

pytestmark = pytest.mark.ros


def dump(node, fqn):
    """Return what ``ros2 param dump fqn`` prints, as the YAML's dict."""
    from rcl_interfaces.srv import GetParameters, ListParameters
    from rclpy.parameter import parameter_value_to_python
    names = call(node, ListParameters, f'{fqn}/list_parameters').result.names
    values = call(node, GetParameters, f'{fqn}/get_parameters',
                  GetParameters.Request(names=list(names))).values
    assert len(values) == len(names)  # a parameter with no value empties the answer
    params = {}
    for name, value in sorted(zip(names, values)):
        level, *path, leaf = [params] + name.split('.')
        for key in path:
            level = level.setdefault(key, {})
            assert isinstance(level, dict), f'{name} collides with a parameter {key}'
        assert leaf not in level, f'{name} collides with {leaf}.*'
        level[leaf] = parameter_value_to_python(value)
    return {fqn: {'ros__parameters': params}}


@pytest.mark.parametrize('name,params', [
    ('learner', {'checkpoint': ''}),
    ('scan_bumper', {'zones': {'front': {'min_angle': -0.3, 'max_angle': 0.3}}}),
])
def test_a_dump_loads_back_into_the_same_parameters(ros_node, nodes, tmp_path, name,
                                                    params):
    # the learner's dump was {} (reaction_angles had no value), scan_bumper's failed
    # (the list zones collided with zones.<name>.*), and a nested YAML of the zones
    # fell back to the default zones
    from ros_harness import spin_until
    ns = f'/dump_{name}_{len(params)}'
    given = tmp_path / 'given.yaml'  # as a user writes it: nested
    values = dict(params, use_sim_time=False)
    given.write_text(yaml.safe_dump({'/**': {'ros__parameters': values}}))
    first = nodes(name, params_file=str(given), remaps={'__ns': ns})
    fqn = f'{ns}/{name}'
    assert spin_until(ros_node, lambda: (name, ns) in ros_node.get_node_names_and_namespaces(),
                      30), first.output()
    before = dump(ros_node, fqn)
    assert before[fqn]['ros__parameters']
    path = tmp_path / 'dump.yaml'
    path.write_text(yaml.safe_dump(before))
    first.stop()
    # gone from the graph first: a service client could otherwise match the stopped
    # node's service and wait for an answer that never comes (a 3-worker run did)
    assert spin_until(ros_node, lambda: (name, ns) not in
                      ros_node.get_node_names_and_namespaces(), 30)
    second = nodes(name, params_file=str(path), remaps={'__ns': ns})
    assert spin_until(ros_node, lambda: second.alive() and 'zones' in second.output()
                      if name == 'scan_bumper' else second.alive(), 30), second.output()
    again = dump(ros_node, fqn)
    assert again == before, second.output()
    if name == 'scan_bumper':
        assert set(before[fqn]['ros__parameters']['zones']) == {'front'}
