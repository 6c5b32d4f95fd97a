"""
Durable learning at fleet rates: sustained presentations per second into the learner.

20,000 presentations (30 steps each) are published to a learner with its journal
and snapshots on, as fast as it takes them: the publisher keeps at most ``WINDOW``
presentations ahead of what the learner reports learned (its diagnostics), well
inside the topic's depth of 1000, so nothing is dropped for want of room; gaps and
DDS message-lost events are still read from the learner's diagnostics and printed.
Baseline in the same run: a bare rclpy subscriber that only counts the same
messages, paced the same way.
"""

import json
import os
import tempfile
import time

import numpy as np

from bumper_mdp.app.processes import NodeProcess

WINDOW = 500

COUNTER = '''
import rclpy
from std_msgs.msg import Int64, String
from bumper_mdp.nodes.common import LATCHED_QOS, PRESENTATIONS_QOS
rclpy.init()
node = rclpy.create_node('counter')
pub = node.create_publisher(Int64, 'counted', LATCHED_QOS)
n = [0]
def on_msg(msg):
    n[0] += 1
    if n[0] % 50 == 0:
        pub.publish(Int64(data=n[0]))
node.create_subscription(String, 'presentations', on_msg, PRESENTATIONS_QOS)
try:
    rclpy.spin(node)
except KeyboardInterrupt:
    pass
'''


def messages(n, m, K, seed=0):
    """``n`` presentation messages of a random model, named, indexed, as JSON text."""
    from bumper_mdp.io.presentations import dumps
    from bumper_mdp.mdp.model import random_model
    from bumper_mdp.mdp.operator import simulate
    rng = np.random.default_rng(seed)
    model = random_model(m, K, rng)
    out = [dumps(p, model.states, model.decisions, {'session': 'bench', 'index': q})
           for q, p in enumerate(simulate(model, n, 30, rng))]
    return model, out


def drive(node, texts, progress):
    """Publish ``texts`` keeping at most WINDOW ahead of ``progress()``; returns times."""
    import rclpy
    from std_msgs.msg import String
    from bumper_mdp.nodes.common import PRESENTATIONS_QOS
    pub = node.create_publisher(String, 'presentations', PRESENTATIONS_QOS)
    deadline = time.monotonic() + 20
    while pub.get_subscription_count() == 0 and time.monotonic() < deadline:
        rclpy.spin_once(node, timeout_sec=0.05)
    time.sleep(0.5)
    n, sent, marks = len(texts), 0, []
    t0 = time.perf_counter()
    stop = time.monotonic() + 600
    while progress() < n and time.monotonic() < stop:
        while sent < n and sent - progress() < WINDOW:
            pub.publish(String(data=texts[sent]))
            sent += 1
        rclpy.spin_once(node, timeout_sec=0.0005)
        while len(marks) < 10 and progress() >= (len(marks) + 1) * n // 10:
            marks.append(time.perf_counter() - t0)
    node.destroy_publisher(pub)
    return marks


def run_one(label, texts, start):
    """Start the receiver with ``start(out)``, drive it, return its rates."""
    import rclpy
    from diagnostic_msgs.msg import DiagnosticArray
    from std_msgs.msg import Int64
    from bumper_mdp.nodes.common import LATCHED_QOS
    with tempfile.TemporaryDirectory() as out:
        rclpy.init()
        node = rclpy.create_node('durability_bench')
        state = {'n': 0, 'diag': {}}

        def on_diag(msg):
            for s in msg.status:
                if s.name.endswith('learner: inverse problem'):
                    values = {kv.key: kv.value for kv in s.values}
                    state['n'], state['diag'] = int(values['presentations']), values
        node.create_subscription(DiagnosticArray, '/diagnostics', on_diag, 100)
        node.create_subscription(Int64, 'counted', lambda m: state.update(n=m.data),
                                 LATCHED_QOS)
        proc, checkpoint = start(out)
        try:
            marks = drive(node, texts, lambda: state['n'])
            size = os.path.getsize(checkpoint) if checkpoint and os.path.exists(checkpoint) \
                else None
        finally:
            proc.close()
            node.destroy_node()
            rclpy.try_shutdown()
        snapshot = None
        if checkpoint and os.path.exists(checkpoint):
            with open(checkpoint) as f:
                snapshot = json.load(f)['estimator']['presentations']
    n = len(texts)
    if len(marks) < 10:
        print(f'  {label:<34}: STALLED at {state["n"]} of {n}')
        return None
    first = (n // 10) / marks[0]
    last = (n - 9 * n // 10) / (marks[9] - marks[8])
    print(f'  {label:<34}: {n / marks[9]:7.0f} presentations/s over {n} '
          f'(first 10% {first:6.0f}/s, last 10% {last:6.0f}/s, last/first {last / first:.2f})')
    diag = state['diag']
    if diag:
        print(f'  {"":<34}  learned {state["n"]}, snapshot {size} bytes '
              f'({snapshot} presentations); repeats {diag.get("repeats")}, gaps '
              f'{diag.get("gaps")}, lost {diag.get("lost")}, rejected {diag.get("rejected")}')
    return n / marks[9]


def main(quick=False):
    """Run the durability benchmark at m=K=2 and m=5, K=4."""
    import sys
    n = 2000 if quick else 20000
    print(f'== learner throughput with durability on ({n} presentations of 30 steps, '
          f'window {WINDOW}; baseline: a bare rclpy subscriber)')
    for m, K in ((2, 2), (5, 4)):
        model, texts = messages(n, m, K)

        def learner(out, model=model):
            from bumper_mdp.mdp.model import save_model
            path = os.path.join(out, 'model.yaml')
            save_model(model, path)
            ckpt = os.path.join(out, 'ckpt.json')
            return NodeProcess('learner', out, {'model_file': path, 'checkpoint': ckpt}), ckpt

        def counter(out):
            return NodeProcess('counter', out, cmd=[sys.executable, '-c', COUNTER]), None
        base = run_one(f'm={m} K={K} bare subscriber (baseline)', texts, counter)
        rate = run_one(f'm={m} K={K} learner, journal + snapshots', texts, learner)
        if base and rate:
            print(f'  {"":<34}  learner / bare subscriber: {rate / base:.2f}')
