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
