"""Starting and stopping node processes (bumper_mdp.app.processes), without DDS."""

import sys

from bumper_mdp.app.processes import NodeProcess, ros_value


def test_output_stays_readable_after_close(tmp_path):
    proc = NodeProcess('printer', tmp_path, cmd=[sys.executable, '-c', 'print("hello")'])
    proc.proc.wait(30)
    proc.close()
    assert 'hello' in proc.output()
    assert proc.proc.returncode == 0


def test_parameter_values_are_written_as_ros_args_want_them():
    assert ros_value(True) == 'true' and ros_value([1.5, -2]) == '[1.5,-2]'
    assert ros_value('') == "''" and ros_value(['a', 'b']) == '[a,b]'


def test_each_test_worker_has_a_ros_domain_of_its_own_within_the_safe_ones():
    """Workers inherit the controller's domain: on one, their topics reached each other."""
    from conftest import worker_domain
    assert [worker_domain('57', f'gw{n}') for n in range(3)] == ['57', '58', '59']
    assert worker_domain('101', 'gw1') == '1'  # 0 is everyone's default; 102 is unsafe
    assert len({worker_domain('5', f'gw{n}') for n in range(101)}) == 101
