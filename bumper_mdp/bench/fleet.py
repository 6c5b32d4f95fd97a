"""
A fleet feeding one learner: N = 1, 2, 3 robots over DDS, at a fixed real-time factor.

Each robot is the demo's (base_sim markov world, scripted operator, recorder, mux,
executor) in its own namespace; one learner takes them all. Measured per N: the
presentations learned per wall second once the first one arrived, the speed-up over
one robot (the baseline, same run), and the wall time until the learner is confident
(>= 0.95). The real-time factor is low enough that one robot uses well under a third
of the machine, so N robots should scale until the cores run out.
"""

import os
import tempfile
import time

import numpy as np

from bumper_mdp.io.resources import config_path

RTF, BUMPS = 5.0, 10


def one_fleet(robots, presentations, seed=0):
    """Run ``robots`` robots until ``presentations`` are learned; returns the figures."""
    import rclpy
    from bumper_mdp.app.demo import Demo
    from bumper_mdp.app.demo_args import DemoOptions
    from bumper_mdp.app.processes import child_env
    from bumper_mdp.nodes.demo_monitor import Monitor
    with tempfile.TemporaryDirectory() as out:
        args = DemoOptions(
            world='markov', model=str(config_path('paper_table1.yaml')), teach=presentations,
            run=1, bumps=BUMPS, rtf=RTF, seed=seed, out=out, robots=robots,
            exploration='none')
        demo = Demo(args)
        os.environ.update(child_env(out))
        rclpy.init()
        mon = None
        try:
            demo.start()
            mon = Monitor(demo.model, demo.namespaces)
            demo.wait_connected(mon)
            arrivals, confident = [], None
            deadline = time.monotonic() + 300
            while len(mon.presentations) < presentations and time.monotonic() < deadline:
                n = len(mon.presentations)
                rclpy.spin_once(mon, timeout_sec=0.05)
                demo.check_alive()
                now = time.monotonic()
                arrivals += [now] * (len(mon.presentations) - n)
                if confident is None and mon.confidence >= 0.95:
                    confident = now
        finally:
            if mon is not None:
                mon.destroy_node()
            rclpy.try_shutdown()
            demo.stop()
    first = arrivals[0]
    rate = (len(arrivals) - 1) / (arrivals[-1] - first) if len(arrivals) > 1 else 0.0
    return {'robots': robots, 'presentations': len(arrivals), 'rate': rate,
            'confident_after': (confident - first) if confident else None}


def main(quick=False):
    """Print learned presentations per wall second for 1, 2, 3 robots."""
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    per_robot = 6 if quick else 15
    print(f'== fleet: N robots (markov world, {RTF:g}x real time, {BUMPS} bumps per '
          f'presentation) feeding one learner; {per_robot} presentations per robot')
    res = [one_fleet(n, per_robot * n) for n in (1, 2, 3)]
    base = res[0]['rate']
    for r in res:
        conf = (f'{r["confident_after"]:.1f} s' if r['confident_after'] is not None
                else 'not within the run')
        print(f'  N={r["robots"]}: {r["presentations"]} presentations, '
              f'{r["rate"]:.2f} learned per wall second ({r["rate"] / base:.2f}x one robot; '
              f'target at N=3 >= 2.4x), confident {conf} after the first')
    return np.array([r['rate'] for r in res])
