"""
Turns as commanded on a free-running world: reactions closed on odometry against timed.

For each world (the kinematic room, MuJoCo physics), both free-running on the wall
clock at real time as a robot does, and for each driver (policy_executor,
scripted_operator) driving base_sim alone, with two busy loops beside it: every
reaction's turn measured on the odometry against the angle commanded
(``reaction_result``), once with ``reaction_control`` ``odometry`` and once ``timed``
(the baseline), on the same world seed. Printed per world and control: the median,
p95 and max of |error| in degrees over every reaction, and the ratio of the timed p95
to the closed p95 per seed with its spread.
"""

import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from bumper_mdp.io.resources import config_path
from bumper_mdp.robot.reactions import turn_errors_deg

WORLDS = ('room', 'mujoco')
CONTROLS = ('odometry', 'timed')
#: Each driver's parameters for a world seed.
DRIVERS = {'policy_executor': lambda seed: {'initial_strategy': ['back_turn_right',
                                                                 'back_turn_left']},
           'scripted_operator': lambda seed: {'strategies': '1,2 2,1', 'seed': seed,
                                              'bumps_per_presentation': 4}}


def busy_loops(n=2):
    """Start ``n`` processes that each keep a core busy (stopped by the caller)."""
    return [subprocess.Popen([sys.executable, '-c', 'while True: pass'],
                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            for _ in range(n)]


def reaction_errors(world, control, driver, seed, seconds, room):
    """Run base_sim and one driver for ``seconds`` wall s; return |turn error| (deg) each."""
    import rclpy
    from std_msgs.msg import Float64MultiArray
    from bumper_mdp.app.processes import child_env, NodeProcess
    from bumper_mdp.nodes.common import EVENTS_QOS
    from bumper_mdp.nodes.messages import reaction_result_from_msg
    with tempfile.TemporaryDirectory() as logs:
        os.environ.update(child_env(logs))
        procs = [NodeProcess('base_sim', logs, {'world': world, 'room_file': room,
                                                'seed': seed}),
                 NodeProcess(driver, logs, dict(DRIVERS[driver](seed),
                                                reaction_control=control))]
        rclpy.init()
        node = rclpy.create_node('bench_reactions')
        results = []
        node.create_subscription(Float64MultiArray, 'reaction_result',
                                 lambda m: results.append(reaction_result_from_msg(m)[2]),
                                 EVENTS_QOS)  # the drivers' own messages: well-formed
        try:
            end = time.monotonic() + seconds
            while time.monotonic() < end:
                rclpy.spin_once(node, timeout_sec=0.1)
        finally:
            node.destroy_node()
            rclpy.try_shutdown()
            for p in procs:
                p.close()
    return turn_errors_deg(results)


def main(quick=False):
    """Print the turn errors per world and control, and the timed / closed ratios."""
    seeds = (1,) if quick else (1, 2, 3)
    seconds = 30.0 if quick else 45.0
    room = str(config_path('rooms/l_shaped.yaml'))
    print(f'reactions on a free-running world at real time, two busy loops beside it; '
          f'{seconds:.0f} s per driver, seeds {list(seeds)}, room {os.path.basename(room)}')
    busy = busy_loops(2)
    try:
        for world in WORLDS:
            errors = {c: [] for c in CONTROLS}
            ratios = []
            for seed in seeds:
                p95 = {}
                for control in CONTROLS:
                    e = []
                    for driver in DRIVERS:
                        e += reaction_errors(world, control, driver, seed, seconds, room)
                    errors[control] += e
                    p95[control] = float(np.percentile(e, 95)) if e else math.nan
                if all(math.isfinite(v) for v in p95.values()):  # both measured
                    ratios.append(p95['timed'] / p95['odometry'])
            for control in CONTROLS:
                e = errors[control]
                if not e:
                    print(f'  {world:7s} {control:9s} no reaction measured')
                    continue
                print(f'  {world:7s} {control:9s} turn error deg: median {np.median(e):5.2f}  '
                      f'p95 {np.percentile(e, 95):5.2f}  max {max(e):5.2f}  n {len(e)}')
            if ratios:
                print(f'  {world:7s} p95 timed / closed per seed: '
                      f'{np.round(ratios, 2).tolist()} (median {np.median(ratios):.2f})')
            else:
                print(f'  {world:7s} p95 timed / closed: no seed measured both')
    finally:
        for b in busy:
            b.kill()
