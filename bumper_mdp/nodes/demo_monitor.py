"""The demo's own rclpy node: watches the loop and switches who drives."""

import bisect
import json

from diagnostic_msgs.msg import DiagnosticArray
from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
import rclpy
from rclpy.node import Node
from std_msgs.msg import Float64, Float64MultiArray, Int32MultiArray, String

from bumper_mdp.io.errors import InputError
from bumper_mdp.mdp.model import describe_strategy
from bumper_mdp.nodes.cmd_vel_mux import TELEOP_SOURCE
from bumper_mdp.nodes.common import EVENTS_QOS, LATCHED_QOS, PRESENTATIONS_QOS, STREAM_QOS
from bumper_mdp.nodes.messages import array_from_msg, reaction_result_from_msg

#: The learner's diagnostics counters that together count the presentations it took.
TAKEN = ('presentations', 'held', 'refused', 'repeats', 'out_of_order')


class Monitor(Node):
    """Collects presentations, the learner's strategy and estimates, sim time."""

    def __init__(self, model, namespaces=('',), **kwargs):
        # No use_sim_time: waking on every /clock tick would slow the whole loop down;
        # simulated time is read off the presentations' stamps instead.
        super().__init__('demo_monitor', **kwargs)
        self.model = model
        self.presentations, self.strategy, self.payoffs = [], None, None
        self.confidence = 0.0
        self.phase2_from = None
        self.create_subscription(String, 'presentations', self.on_presentation,
                                 PRESENTATIONS_QOS)
        self.create_subscription(Int32MultiArray, 'strategy', self.on_strategy, LATCHED_QOS)
        self.reaction_strategy = None  # discovering: the learner's turn (rad) per state
        self.create_subscription(
            Float64MultiArray, 'reaction_strategy',
            lambda m: setattr(self, 'reaction_strategy', tuple(m.data)), LATCHED_QOS)
        self.namespaces = list(namespaces)
        #: the ReactionResult of every reaction_result of the executors and operators
        self.reaction_results = []
        self.actives = {}   # namespace -> the strategy its executor runs
        self.reactions = {}  # namespace -> the turn (rad) per state its executor runs
        for ns in self.namespaces:
            self.create_subscription(Int32MultiArray, f'{ns}/active_strategy'.lstrip('/'),
                                     lambda m, ns=ns: self.on_active(ns, m), LATCHED_QOS)
            self.create_subscription(
                Float64MultiArray, f'{ns}/reaction_result'.lstrip('/'),
                self.on_reaction_result, EVENTS_QOS)
            self.create_subscription(
                Float64MultiArray, f'{ns}/active_reactions'.lstrip('/'),
                lambda m, ns=ns: self.reactions.__setitem__(ns, tuple(m.data)), LATCHED_QOS)
        self.create_subscription(Float64MultiArray, 'payoff_estimates', self.on_payoffs,
                                 LATCHED_QOS)
        self.create_subscription(Float64, 'confidence', self.on_confidence, LATCHED_QOS)
        # what the learner believed after each presentation it took: (taken, confidence,
        # strategy it has run), in the order it said so
        self.beliefs = []
        self.create_subscription(DiagnosticArray, '/diagnostics', self.on_diagnostics,
                                 STREAM_QOS)

    def spin_once(self, timeout: float = 0.05) -> None:
        """Take what has come (waiting ``timeout`` s at most for something to)."""
        rclpy.spin_once(self, timeout_sec=timeout)

    def on_diagnostics(self, msg):
        for status in msg.status:
            if not status.name.endswith(': inverse problem'):
                continue
            values = {kv.key: kv.value for kv in status.values}
            try:
                taken = sum(int(values.get(k, 0)) for k in TAKEN)
                confidence = float(values.get('confidence', 0.0))
            except ValueError:
                continue
            if not self.beliefs or taken > self.beliefs[-1][0]:
                running = values.get('reactions_running') or values.get('running', 'none yet')
                self.beliefs.append((taken, confidence, running))

    def learned_at(self, p):
        """
        Return ``(confidence, strategy)`` the learner said once it had taken ``p``.

        None until it has said so. ``strategy`` is the one it had the executor run, in
        words.
        """
        n = next(i for i, q in enumerate(self.presentations) if q is p) + 1
        k = bisect.bisect_left([b[0] for b in self.beliefs], n)
        return self.beliefs[k][1:] if k < len(self.beliefs) else None

    def on_confidence(self, msg):
        self.confidence = msg.data

    def on_presentation(self, msg):
        self.presentations.append(json.loads(msg.data))

    def on_strategy(self, msg):
        self.strategy = tuple(msg.data)

    def on_active(self, ns, msg):
        self.actives[ns] = tuple(msg.data)

    @property
    def active(self):
        """Return the first robot's active strategy (shown in the phases), or None."""
        return self.actives.get(self.namespaces[0])

    def on_payoffs(self, msg):
        """Keep the learner's payoff estimates, ``r_hat[k][i]`` (a malformed one: the last)."""
        try:
            self.payoffs = array_from_msg(msg, ('decision', 'state'))
        except InputError:
            pass

    def on_reaction_result(self, msg):
        """Keep what a reaction did (a malformed message: skipped)."""
        try:
            self.reaction_results.append(reaction_result_from_msg(msg)[2])
        except InputError:
            pass

    def policy_presentations(self):
        """
        Presentations wholly after the switch to the executor.

        The one running at the switch started where the last finished one ended; it
        is part operator, part policy, so it counts for neither; nor does one the
        operator still drove while the switch took effect (its ``decided_by`` says
        so: a lock-stepped world runs many bumps in that time). In a fleet each robot
        runs on its own simulated clock: the switch is per session.
        """
        if self.phase2_from is None:
            return []
        return [p for p in self.presentations if p['t_start'] > self.switch_of(p) and
                TELEOP_SOURCE not in (p.get('decided_by') or ())]

    def switch_of(self, p):
        """Return the switch time on the clock of ``p``'s robot."""
        if isinstance(self.phase2_from, dict):
            return self.phase2_from.get(p.get('session'), float('inf'))
        return self.phase2_from

    def mark_switch(self, sessions):
        """Note the switch: per session, the end of its last presentation so far."""
        if len(sessions) == 1:
            self.phase2_from = self.sim_now()
        else:
            last = {}
            for p in self.presentations:
                last[p.get('session')] = max(last.get(p.get('session'), 0.0), p['t_end'])
            self.phase2_from = {s: last.get(s, self.sim_now()) for s in sessions}
        return self.phase2_from

    def sim_now(self):
        """Return the simulated time at the end of the last presentation (s)."""
        return self.presentations[-1]['t_end'] if self.presentations else 0.0

    def show(self, strategy):
        """Show a strategy for people."""
        if strategy is None:
            return 'none yet'
        return describe_strategy(strategy, self.model.states, self.model.decisions)

    def set_enabled(self, node, value, timeout=10.0):
        """Set ``enabled`` on another node through its parameter service."""
        self.set_flag(node, 'enabled', value, timeout)

    def set_flag(self, node, name, value, timeout=10.0):
        """Set the bool parameter ``name`` of another node through its parameter service."""
        client = self.create_client(SetParameters, f'{node}/set_parameters')
        if not client.wait_for_service(timeout_sec=timeout):
            raise RuntimeError(f'{node} has no parameter service')
        req = SetParameters.Request(parameters=[Parameter(
            name=name, value=ParameterValue(type=ParameterType.PARAMETER_BOOL,
                                            bool_value=value))])
        future = client.call_async(req)
        rclpy.spin_until_future_complete(self, future, timeout_sec=timeout)
        result = future.result()
        if result is None or not result.results[0].successful:
            raise RuntimeError(f'could not set {node}.{name}={value}')
        self.destroy_client(client)
