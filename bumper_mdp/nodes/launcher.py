"""
The node executables' entry points: a stop while a node is still importing is quiet.

Importing rclpy and the maths takes a node half a second. A Ctrl-C, or ``ros2
launch``'s SIGINT, in that time raised KeyboardInterrupt in the middle of an import
and printed a traceback (exit -2), as a launch whose other node failed at once does
to all of them. Here the signal is only noted while the node's module is imported;
the node then says it stopped while starting and exits 0, as it does once running.

Tests: test_common_ros.py.
"""

import _signal  # the C module: in place within a millisecond (``signal`` takes ten)
import importlib
import sys


def start(module):
    """Import ``bumper_mdp.nodes.<module>`` with stops noted, then run its ``main``."""
    stops = []

    def noted(signum, frame):
        stops.append(signum)
    previous = {sig: _signal.signal(sig, noted) for sig in (_signal.SIGINT, _signal.SIGTERM)}
    node = importlib.import_module(f'bumper_mdp.nodes.{module}')
    for sig, handler in previous.items():
        _signal.signal(sig, handler)
    if stops:
        print(f'[{module}] stopped while starting', flush=True)
        return 0
    return node.main()


def _entry(module):
    def run():
        return start(module)
    run.__doc__ = f'Run the {module} node.'
    run.__name__ = module
    return run


#: One entry point per node (setup.py's NODES name them).
base_sim = _entry('base_sim')
policy_executor = _entry('policy_executor')
teleop_recorder = _entry('teleop_recorder')
learner = _entry('learner')
scripted_operator = _entry('scripted_operator')
keyboard_teleop = _entry('keyboard_teleop')
cmd_vel_mux = _entry('cmd_vel_mux')
scan_bumper = _entry('scan_bumper')
hazard_relay = _entry('hazard_relay')
kobuki_relay = _entry('kobuki_relay')

if __name__ == '__main__':
    sys.exit(start(sys.argv.pop(1)))
