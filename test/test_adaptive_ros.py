"""
Adaptive through the nodes: the executor drives, the world changes, the learner follows.

Markov world over DDS (base_sim, teleop_recorder, learner, policy_executor; no
operator): the learner is primed with 40 taught presentations of Table 1, so it
starts on Table 1's optimum (1,2); after 3 presentations the world switches to Table
1 with its decisions' numbers swapped (optimum (2,1)). With ``exploration:
thompson`` the learner comes to believe the new optimum best and the executor takes
mostly its decisions. base_sim is lock-stepped, as in the demo: free-running at 40x
on a busy machine the controllers fell behind (the executor's share was 64% once).
(The same run with ``none`` is not asserted: through the nodes its end varied from
run to run, 0% to 100% of the new optimum's decisions; docs/benchmarks.md.)
"""

import json

import numpy as np
import pytest
from std_msgs.msg import Int32MultiArray, String

from bumper_mdp.app.processes import NodeProcess
from bumper_mdp.io.presentations import write_jsonl
from bumper_mdp.mdp.model import load_model
from bumper_mdp.mdp.operator import simulate
from bumper_mdp.nodes.common import LATCHED_QOS, PRESENTATIONS_QOS
from conftest import TABLE1, TABLE1_SWAPPED
from ros_harness import spin_until

pytestmark = pytest.mark.ros
BUMPS, DRIFT_AT, TOTAL = 15, 3, 40
#: Lock-stepped, base_sim steps once per command: the executor commands once a step.
TIME_STEP = 0.1
NEW = (1, 0)


def run(ros_node, out, exploration):
    """Run the loop in its own namespace; returns presentations, active and best strategies."""
    ns = f'/adapt_{exploration}'
    table1 = load_model(TABLE1)
    prime = out / 'taught.jsonl'
    write_jsonl(prime, simulate(table1, 40, BUMPS, np.random.default_rng(0)), table1.states,
                table1.decisions)
    seen, active, best = [], [], []
    ros_node.create_subscription(String, f'{ns}/presentations',
                                 lambda m: seen.append(json.loads(m.data)), PRESENTATIONS_QOS)
    ros_node.create_subscription(Int32MultiArray, f'{ns}/active_strategy',
                                 lambda m: active.append(tuple(m.data)), LATCHED_QOS)
    ros_node.create_subscription(Int32MultiArray, f'{ns}/best_strategy',
                                 lambda m: best.append(tuple(m.data)), LATCHED_QOS)
    common = {'use_sim_time': True, 'model_file': str(TABLE1)}
    logs = out / 'logs'
    procs = [
        NodeProcess('base_sim', logs, {'world': 'markov', 'publish_clock': True, 'seed': 3,
                                       'real_time_factor': 100.0, 'time_step': TIME_STEP,
                                       'lockstep': True,  # as the demo: see base_sim
                                       'model_file': str(TABLE1),
                                       'drift_file': str(TABLE1_SWAPPED),
                                       'drift_at_presentation': DRIFT_AT,
                                       'bumps_per_presentation': BUMPS},
                    remaps={'__ns': ns}),
        NodeProcess('teleop_recorder', logs, dict(common, bumps_per_presentation=BUMPS,
                                                  session_dir=str(out), session_name='s'),
                    remaps={'__ns': ns}),
        NodeProcess('learner', logs, dict(common, exploration=exploration, seed=1,
                                          prime_files=[str(prime)]), remaps={'__ns': ns}),
        NodeProcess('policy_executor', logs, dict(common, enabled=True,
                                                  control_rate=1.0 / TIME_STEP),
                    remaps={'__ns': ns}),
    ]
    try:
        assert spin_until(ros_node, lambda: len(seen) >= TOTAL, 150), procs[0].output()
    finally:
        for p in procs:
            p.close()
        (out / 'outputs.txt').write_text('\n'.join(p.output() for p in procs))
    return seen, active, best


def new_optimum_share(seen):
    """Share of the decisions from presentation DRIFT_AT + 21 on that the new optimum takes."""
    names, states = ('back_turn_left', 'back_turn_right'), ('left_bumper', 'right_bumper')
    late = seen[DRIFT_AT + 20:TOTAL]
    return float(np.mean([names.index(d) == NEW[states.index(s)]
                          for p in late for d, s in zip(p['decisions'], p['states'])]))


def test_exploring_the_executor_follows_the_changed_world(ros_node, tmp_path):
    seen, active, best = run(ros_node, tmp_path, 'thompson')
    share = new_optimum_share(seen)
    print(f'\nthompson: believed best at the end {[k + 1 for k in best[-1]]}, running '
          f'{[k + 1 for k in active[-1]]}; decisions of the new optimum from presentation '
          f'{DRIFT_AT + 21} on: {share:.0%}')
    assert best[-1] == NEW  # it believes the new optimum best
    # and the executor runs it mostly: it still explores (71-89% in six lock-stepped
    # runs, four of them beside two busy loops)
    assert share >= 0.6
    assert 'the world changed' in (tmp_path / 'outputs.txt').read_text()
