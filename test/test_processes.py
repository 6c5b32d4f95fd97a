"""Starting and stopping node processes (bumper_mdp.app.processes), without DDS."""

import sys

import pytest

from bumper_mdp.app.processes import NodeProcess, ros_value


def test_output_stays_readable_after_close(tmp_path):
    proc = NodeProcess('printer', tmp_path, cmd=[sys.executable, '-c', 'print("hello")'])
    proc.proc.wait(30)
    proc.close()
    assert 'hello' in proc.output()
    assert proc.proc.returncode == 0


def test_parameter_values_are_written_as_ros_args_want_them():
    assert ros_value(True) == 'true' and ros_value([1.5, -2]) == '[1.5,-2]'
    assert ros_value('') == "''" and ros_value(['a', 'b']) == "['a','b']"
    assert ros_value("it's") == "'it''s'"  # YAML's single quote, doubled


@pytest.mark.ros
@pytest.mark.parametrize('name', ['true', '123', '[a, b]', "it's"])
def test_a_string_parameter_that_reads_as_yaml_stays_a_string(tmp_path, name):
    """``teach --session true`` made the recorder exit 2: -p session_name:=true is a bool."""
    import time
    rec = NodeProcess('teleop_recorder', tmp_path / 'logs',
                      {'session_name': name, 'session_dir': str(tmp_path)})
    try:
        end = time.monotonic() + 20
        while time.monotonic() < end and not (tmp_path / f'{name}.jsonl').exists() \
                and rec.alive():
            time.sleep(0.1)
        assert (tmp_path / f'{name}.jsonl').exists() and rec.alive(), rec.output()
    finally:
        rec.close()


def test_each_test_worker_has_a_ros_domain_of_its_own_within_the_safe_ones():
    """Workers inherit the controller's domain: on one, their topics reached each other."""
    from conftest import worker_domain
    assert [worker_domain('57', f'gw{n}') for n in range(3)] == ['57', '58', '59']
    assert worker_domain('101', 'gw1') == '1'  # 0 is everyone's default; 102 is unsafe
    assert len({worker_domain('5', f'gw{n}') for n in range(101)}) == 101
