"""
Benchmarks over DDS: reaction latency, simulator speed-up, the node pipeline.

Every node runs in its own process, on loopback DDS, exactly as in the demo.
Baselines in the same run: a bare rclpy echo node for the latency, real time
(1x) for the speed-up, and the offline core for the pipeline.

No test of its own: it times the nodes that the test_*_ros.py files test;
``bumper-mdp bench ros --quick`` runs it.
"""

import contextlib
import os
import re
import sys
import tempfile
import time

import numpy as np

from bumper_mdp.app.processes import child_env, NodeProcess

ECHO = '''
import rclpy
from geometry_msgs.msg import Twist
from std_msgs.msg import Header
from bumper_mdp.nodes.common import EVENTS_QOS, STREAM_QOS
rclpy.init()
node = rclpy.create_node('echo')
pub = node.create_publisher(Twist, 'cmd_vel', STREAM_QOS)
def on_bump(msg):
    t = Twist(); t.linear.x = -0.1; pub.publish(t)
node.create_subscription(Header, 'bumper', on_bump, EVENTS_QOS)
try:
    rclpy.spin(node)
except KeyboardInterrupt:
    pass
'''


class Procs:
    """The bench's node processes; stopped together with SIGINT to their groups."""

    def __init__(self, out):
        self.out, self.procs = out, []

    def start(self, name, params=(), cmd=None):
        proc = NodeProcess(name, self.out, params=dict(params), cmd=cmd)
        self.procs.append(proc)
        return proc

    def stop(self):
        for proc in self.procs:
            proc.close()
        self.procs = []


@contextlib.contextmanager
def bench_node(name):
    """Yield ``(node, out)``: the bench's own rclpy node, logs in a temporary folder."""
    import rclpy
    with tempfile.TemporaryDirectory() as out:
        os.environ.update(child_env(out))
        rclpy.init()
        node = rclpy.create_node(name)
        try:
            yield node, out
        finally:
            node.destroy_node()
            rclpy.try_shutdown()


def latency(samples):
    """Measure bump -> first reaction cmd_vel, in wall time across processes."""
    import rclpy
    from geometry_msgs.msg import Twist
    from std_msgs.msg import Header
    from bumper_mdp.nodes.common import EVENTS_QOS
    results = {}
    with bench_node('latency_bench') as (node, out):
        got = []
        node.create_subscription(Twist, 'cmd_vel', lambda m: got.append(
            (time.perf_counter(), m.linear.x)), 100)
        pub = node.create_publisher(Header, 'bumper', EVENTS_QOS)
        for label, cmd in (('bare rclpy echo (baseline)',
                            [sys.executable, '-c', ECHO]),
                           ('policy_executor', None)):
            procs = Procs(out)
            procs.start('policy_executor', [
                ('backup_duration', 0.02), ('turn_rate', 10.0),
                ('turn_angles', '[0.2,-0.2]'), ('control_rate', 50.0),
                ('forward_speed', 0.25)], cmd=cmd)
            time.sleep(1.0)
            lat = []
            for n in range(samples + 20):
                got.clear()
                t0 = time.perf_counter()
                pub.publish(Header(frame_id='left_bumper' if n % 2 else 'right_bumper'))
                end = t0 + 1.0
                while time.perf_counter() < end:
                    rclpy.spin_once(node, timeout_sec=0.001)
                    hit = [t for t, v in got if v < 0]
                    if hit:
                        if n >= 20:  # warm-up excluded
                            lat.append(hit[0] - t0)
                        break
                t_next = time.perf_counter() + 0.08  # let the manoeuvre finish
                while time.perf_counter() < t_next:
                    rclpy.spin_once(node, timeout_sec=0.005)
            procs.stop()
            results[label] = np.array(lat) * 1e3
    print(f'== bump -> first reaction cmd_vel across processes ({samples} bumps, wall ms)')
    base = results['bare rclpy echo (baseline)']
    for label, lat in results.items():
        print(f'  {label:<28} p50 {np.percentile(lat, 50):6.3f}  p99 '
              f'{np.percentile(lat, 99):6.3f}  max {lat.max():6.3f}  '
              f'(p99 / baseline p99: {np.percentile(lat, 99) / np.percentile(base, 99):.2f})')


def cpu_seconds(proc):
    """CPU seconds (user + system) the node's process has used so far; Linux /proc."""
    try:
        with open(f'/proc/{proc.pid}/stat') as f:
            fields = f.read().rpartition(')')[2].split()
    except OSError:
        return float('nan')
    return (int(fields[11]) + int(fields[12])) / os.sysconf('SC_CLK_TCK')


def achieved(proc):
    """Parse base_sim's closing line: (sim s, wall s, speed-up, bumps)."""
    text = proc.output()
    m = re.search(r'simulated ([\d.]+) s in ([\d.]+) s wall: ([\d.]+)x real time, (\d+) '
                  r'bumps', text)
    if m is None:
        raise RuntimeError(f'base_sim printed no closing line; its log ends: {text[-300:]}')
    return tuple(float(g) for g in m.groups())


def speedup(seconds):
    """
    Measure the simulator speed-up over real time, alone and with the executor.

    Seconds simulated per bump show whether the behaviour survives the speed-up:
    it stays what it is at 5x as long as the executor keeps up.
    """
    print(f'== simulator speed-up over real time (wall {seconds:.0f} s each; '
          'baseline: real time = 1x)')
    with tempfile.TemporaryDirectory() as out:
        for world in ('room', 'markov'):
            for rtf, with_executor in ((10000.0, False), (5.0, True), (50.0, True),
                                       (100.0, True), (10000.0, True)):
                procs = Procs(out)
                sim = procs.start('base_sim', [('world', world), ('publish_clock', 'true'),
                                               ('real_time_factor', rtf),
                                               ('time_step', 0.05)])
                if with_executor:
                    procs.start('policy_executor', [('use_sim_time', 'true')])
                time.sleep(seconds)
                procs.stop()
                r = achieved(sim)
                asked = 'as fast as it can' if rtf >= 10000 else f'asked {rtf:.0f}x'
                who = 'with policy_executor' if with_executor else 'alone'
                per_bump = f'{r[0] / r[3]:6.2f} s simulated per bump' if r[3] else 'no bumps'
                print(f'  {world:<6} {who:<21} {asked:<18}: {r[2]:7.1f}x real time, '
                      f'{r[3] / r[1]:6.1f} bumps per wall second, {per_bump}')


def pipeline(presentations, steps, rtf, odom_rate=20.0, control_rate=20.0, time_step=0.05,
             lockstep=False, learner_sim_time=True, recorder_sim_time=True,
             label=None):
    """
    Run the paper experiment through base_sim, operator, recorder and learner.

    ``odom_rate``, ``control_rate`` (the operator's command rate), ``time_step``
    (the /clock period), ``lockstep`` (base_sim's) and whether the
    learner and the recorder are on sim time are the levers compared side by side in
    :func:`levers`.
    Returns (wall s, bumps per wall second, share of full-length presentations).
    """
    import json
    import rclpy
    from std_msgs.msg import String
    from bumper_mdp.io.resources import config_path
    from bumper_mdp.mdp.inverse import OnlineEstimator
    from bumper_mdp.mdp.model import load_model
    from bumper_mdp.mdp.operator import simulate
    from bumper_mdp.nodes.common import PRESENTATIONS_QOS
    model = load_model(config_path('paper_table1.yaml'))
    t = time.perf_counter()
    est = OnlineEstimator(2, 2)
    for p in simulate(model, presentations, steps, np.random.default_rng(0)):
        est.update(p)
        est.solve()
    offline = time.perf_counter() - t
    with bench_node('pipeline_bench') as (node, out):
        seen = []
        node.create_subscription(String, 'presentations', lambda m: seen.append(
            json.loads(m.data)), PRESENTATIONS_QOS)
        procs = Procs(out)
        fast = [('backup_duration', 0.1), ('turn_rate', 8.0), ('use_sim_time', 'true'),
                ('control_rate', control_rate)]
        t0 = time.perf_counter()
        sim = procs.start('base_sim', [('world', 'markov'), ('publish_clock', 'true'),
                                       ('real_time_factor', rtf), ('time_step', time_step),
                                       ('odom_rate', odom_rate),
                                       ('lockstep', str(lockstep).lower())])
        procs.start('scripted_operator', fast + [('bumps_per_presentation', steps)])
        procs.start('teleop_recorder', [('use_sim_time', str(recorder_sim_time).lower()),
                                        ('session_dir', out),
                                        ('bumps_per_presentation', steps)])
        learner = procs.start('learner', [('use_sim_time', str(learner_sim_time).lower())])
        while len(seen) < presentations and time.perf_counter() - t0 < 300:
            rclpy.spin_once(node, timeout_sec=0.1)
        wall = time.perf_counter() - t0
        cpu = {proc.name: cpu_seconds(proc) for proc in procs.procs}
        # a presentation cut short means a reaction went missing (the nodes fell behind)
        full = sum(p['ended_by'] == 'bumps' for p in seen) / max(len(seen), 1)
        learned = sum(len(p['decisions']) for p in seen)
        stalled = len(seen) < presentations
        if stalled:
            import shutil
            keep = tempfile.mkdtemp(prefix='bumper_mdp_stall_')
            for proc in procs.procs:
                shutil.copy(proc.log_path, keep)
            print(f'  STALLED after {len(seen)} presentations: node logs kept in {keep}')
        procs.stop()
        r = achieved(sim)
        last = [ln for ln in learner.output().splitlines() if 'strategy (' in ln]
    print(f'== the paper experiment ({presentations} x {steps}) through the node pipeline'
          + (f': {label}' if label else ''))
    print(f'  nodes: {len(seen)} presentations in {wall:.1f} s wall '
          f'({r[0]:.0f} s simulated, {r[2]:.1f}x real time, {r[3] / wall:.0f} bumps per wall '
          f'second, {r[0] / max(r[3], 1):.2f} s simulated per bump; operator backs up '
          f'0.1 s and turns at 8 rad/s)')
    print(f'  {full:.0%} of the presentations full length ({learned} decisions learned; the '
          'rest were cut where a reaction went missing)')
    print(f'  offline core, same experiment (baseline): {offline:.2f} s; ratio '
          f'{wall / offline:.0f}x')
    print('  CPU seconds per node: ' + ', '.join(f'{n} {c:.1f}' for n, c in cpu.items())
          + f' (2 cores: {2 * wall:.0f} available)')
    if last:
        print(f'  learner: {last[-1].split("]: ")[-1]}')
    return wall, r[3] / wall, full


def levers(presentations, steps, rtf):
    """
    Compare the pipeline's levers in one run; ratios against today's settings.

    rclpy.experimental.EventsExecutor is not among them: its timers do not follow a
    simulated clock (ros2/rclcpp#2457), so nodes on sim time stalled with it (no
    presentation in 300 s), and parameter services went unanswered (docs/benchmarks.md).
    """
    runs = [('defaults: odometry, commands, /clock 20 Hz', {}),
            ('odometry 10 Hz', {'odom_rate': 10.0}),
            ('operator commands 10 Hz', {'control_rate': 10.0}),
            ('/clock 10 Hz (time_step 0.1)', {'time_step': 0.1}),
            ('learner on the wall clock', {'learner_sim_time': False}),
            ('base_sim lockstep (cap 1000x)', {'lockstep': True, 'rtf': 1000.0}),
            ('lockstep, learner and recorder on the wall clock',
             {'lockstep': True, 'rtf': 1000.0, 'learner_sim_time': False,
              'recorder_sim_time': False}),
            ('the same, odometry, commands, /clock 10 Hz',
             {'lockstep': True, 'rtf': 1000.0, 'learner_sim_time': False,
              'recorder_sim_time': False, 'odom_rate': 10.0, 'control_rate': 10.0,
              'time_step': 0.1})]
    res = [(label, *pipeline(presentations, steps, kw.pop('rtf', rtf), label=label, **kw))
           for label, kw in runs]
    base = res[0][1]
    print('== pipeline levers, side by side')
    for label, wall, rate, full in res:
        print(f'  {label:52s}: {wall:6.1f} s wall, {rate:5.0f} bumps per wall second, '
              f'{full:4.0%} full length, {base / wall:5.2f}x the defaults')


def learner_update(repeats):
    """Time the learner update + re-solve per presentation against batch LS."""
    from bumper_mdp.mdp.inverse import OnlineEstimator, transition_counts
    from bumper_mdp.mdp.model import random_model
    from bumper_mdp.mdp.operator import simulate
    print('== learner update + re-solve per presentation (30 steps each), after 100')
    for m, K in ((2, 2), (50, 5)):
        print(f'  m={m} K={K}: regressor auto is {OnlineEstimator(m, K).regressor}')
    rng = np.random.default_rng(0)
    for m, K in ((2, 2), (50, 5)):
        model = random_model(m, K, rng)
        ps = simulate(model, 101 + repeats, 30, rng)
        for reg in ('transitions', 'paper'):
            n = K * m * (m if reg == 'transitions' else 1)
            if n * n * 8 > 4e9:
                print(f'  m={m:3d} K={K} {reg:<11}: {n} unknowns, covariance '
                      f'{n * n * 8 / 1e9:.1f} GB: skipped')
                continue
            est = OnlineEstimator(m, K, reg)
            # the cost of an update does not depend on how many came before; the
            # O(n**2) case is warmed up on fewer presentations to keep the bench short
            warm = 100 if n <= 4096 else 5
            for p in ps[:warm]:
                est.update(p)
            times = []
            for p in ps[100:100 + (repeats if n <= 4096 else 3)]:
                t = time.perf_counter()
                est.update(p)
                est.solve()
                times.append(time.perf_counter() - t)
            # baseline: re-fit by batch least squares on all presentations so far
            X = np.array([(transition_counts(p, m, K) if reg == 'transitions' else
                           transition_counts(p, m, K).sum(axis=2)).ravel() for p in ps])
            y = np.array([p.payoff for p in ps])
            t = time.perf_counter()
            for _ in range(3):
                np.linalg.lstsq(X, y, rcond=None)
            batch = (time.perf_counter() - t) / 3
            med = float(np.median(times))
            print(f'  m={m:3d} K={K} {reg:<11}: {n:5d} unknowns, {med * 1e3:8.3f} ms '
                  f'(p90 {np.percentile(times, 90) * 1e3:.3f}); batch least squares refit '
                  f'{batch * 1e3:8.3f} ms, ratio {batch / med:.1f}x')


def main(quick=False):
    """Run the DDS benchmarks."""
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    learner_update(5 if quick else 20)
    latency(50 if quick else 300)
    speedup(3.0 if quick else 8.0)
    levers(10 if quick else 100, 30, 100.0)
