"""
``learner``: the online inverse problem, then the direct problem on its estimates.

Subscribes:
  ``presentations`` (std_msgs/String, reliable, transient local): JSON presentations
  from the recorder; repeats (same ``session`` and ``index``) are dropped, so a
  learner that restarts and is handed the recorder's backlog counts each once.
Publishes:
  ``strategy`` (std_msgs/Int32MultiArray, latched): dim ``state``, 0-based decisions;
  only when it changes, or on ``~/publish_strategy``.
  ``payoff_estimates`` (std_msgs/Float64MultiArray, latched): dims ``decision`` x
  ``state``, ``r_hat[k, i]``; ``transition_estimates``: dims ``decision`` x ``state``
  x ``next_state``, ``P_hat[k, i, j]``.
  ``/diagnostics`` (diagnostic_msgs/DiagnosticArray): presentations seen, unvisited
  (state, decision) pairs, covariance trace, whether the strategy is identifiable.
Services (std_srvs/Trigger): ``~/reset``, ``~/save``, ``~/publish_strategy``.
The estimator is saved to ``checkpoint`` after every update and resumed from it on
start; ``prime_files`` (JSONL or rosbag2) teach it a priori when there is none.
"""

import json
import os

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.node import Node
from std_msgs.msg import Float64MultiArray, Int32MultiArray, String
from std_srvs.srv import Trigger

from bumper_mdp.core.errors import InputError, MultichainError
from bumper_mdp.core.inverse import DEFAULT_REGRESSOR, OnlineEstimator, REGRESSORS
from bumper_mdp.core.model import describe_strategy
from bumper_mdp.core.presentations import load_obj, presentation_from_obj
from bumper_mdp.nodes.common import (
    declare, declare_names, float_array, LATCHED, PRESENTATIONS, run,
    strategy_msg, STREAM)

CHECKPOINT_FORMAT = 'bumper_mdp.learner/1'


class Learner(Node):
    """Learns from each presentation received and publishes the best strategy."""

    def __init__(self):
        super().__init__('learner')
        self.states, self.decisions = declare_names(self)
        self.regressor = declare(self, 'regressor', DEFAULT_REGRESSOR, 'payoff regressor: '
                                 + ' or '.join(REGRESSORS), read_only=True)
        self.forgetting = declare(self, 'forgetting', 1.0, 'RLS and count forgetting '
                                  'factor (1: none)', read_only=True, float_range=(0.5, 1.0))
        self.prior = declare(self, 'prior', 1.0, 'Dirichlet pseudo-count per row of P_hat',
                             read_only=True, float_range=(1e-6, 1e6))
        self.checkpoint = declare(self, 'checkpoint', '', 'estimator file, saved after each '
                                  'update and resumed on start (empty: none)',
                                  read_only=True)
        prime = declare(self, 'prime_files', [''], 'presentations JSONL or rosbag2 to learn '
                        'from at start, when there is no checkpoint', read_only=True)
        self.require_identifiable = declare(
            self, 'require_identifiable', True, 'publish a strategy only once every '
            '(state, decision) pair has been seen')
        self.method = declare(self, 'solver', 'policy-iteration', 'brute or '
                              'policy-iteration', read_only=True)
        self.strategy_pub = self.create_publisher(Int32MultiArray, 'strategy', LATCHED)
        self.payoff_pub = self.create_publisher(Float64MultiArray, 'payoff_estimates',
                                                LATCHED)
        self.transition_pub = self.create_publisher(Float64MultiArray,
                                                    'transition_estimates', LATCHED)
        self.diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics', STREAM)
        self.reset_state()
        if self.checkpoint and os.path.exists(self.checkpoint):
            self.load()
        else:
            self.prime([p for p in prime if p])
        self.create_subscription(String, 'presentations', self.on_presentation,
                                 PRESENTATIONS)
        self.create_service(Trigger, '~/reset', self.on_reset)
        self.create_service(Trigger, '~/save', self.on_save)
        self.create_service(Trigger, '~/publish_strategy', self.on_publish_strategy)
        self.create_timer(1.0, self.publish_diagnostics)
        if self.est.presentations:
            self.publish_all(force=True)

    def reset_state(self):
        self.est = OnlineEstimator(len(self.states), len(self.decisions), self.regressor,
                                   self.forgetting, self.prior)
        self.seen = {}         # session -> highest index learned
        self.strategy = None   # last published
        self.solution = None

    # -- persistence ---------------------------------------------------------------------
    def load(self):
        try:
            with open(self.checkpoint, encoding='utf-8') as f:
                data = json.load(f)
            if data.get('format') != CHECKPOINT_FORMAT:
                raise InputError('format', data.get('format'), f'not {CHECKPOINT_FORMAT}')
            est = OnlineEstimator.from_dict(data['estimator'])
        except (OSError, ValueError, KeyError) as e:
            raise InputError('checkpoint', self.checkpoint, f'unreadable: {e}') from None
        if (est.m, est.K) != (len(self.states), len(self.decisions)) or \
                data.get('states') != list(self.states) or \
                data.get('decisions') != list(self.decisions):
            raise InputError('checkpoint', self.checkpoint, 'was written for other states '
                             f'or decisions ({data.get("states")}, {data.get("decisions")})')
        self.est, self.seen = est, {k: int(v) for k, v in data.get('seen', {}).items()}
        self.get_logger().info(f'resumed from {self.checkpoint}: {est.presentations} '
                               'presentations')

    def save(self):
        if not self.checkpoint:
            return
        data = {'format': CHECKPOINT_FORMAT, 'states': list(self.states),
                'decisions': list(self.decisions), 'seen': self.seen,
                'estimator': self.est.to_dict()}
        tmp = self.checkpoint + '.tmp'
        os.makedirs(os.path.dirname(os.path.abspath(self.checkpoint)), exist_ok=True)
        with open(tmp, 'w', encoding='utf-8') as f:
            json.dump(data, f)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, self.checkpoint)  # atomic: a crash leaves the old or the new

    def prime(self, files):
        from bumper_mdp.bag import read_presentations
        for path in files:
            ps, errors = read_presentations(path, self.states, self.decisions)
            for e in errors:
                self.get_logger().warn(f'prime: skipped {e}')
            for p in ps:
                self.est.update(p)
            self.get_logger().info(f'primed from {path}: {len(ps)} presentations')
        if files:
            self.save()

    # -- learning ------------------------------------------------------------------------
    def on_presentation(self, msg):
        try:
            obj = load_obj(msg.data)
            p = presentation_from_obj(obj, self.states, self.decisions)
        except InputError as e:
            self.get_logger().error(f'presentation rejected: {e}')
            return
        session, index = obj.get('session'), obj.get('index')
        if isinstance(session, str) and isinstance(index, int):
            if index <= self.seen.get(session, -1):
                return  # a repeat from the transient-local backlog
            self.seen[session] = index
        self.est.update(p)
        self.save()
        self.publish_all()

    def solve(self):
        try:
            self.solution = self.est.solve(self.method)
        except (MultichainError, InputError) as e:
            self.get_logger().warn(f'direct problem not solved: {e}')
            self.solution = None
        return self.solution

    def publish_all(self, force=False):
        sol = self.solve()
        self.payoff_pub.publish(float_array(self.est.r_hat, ('decision', 'state')))
        self.transition_pub.publish(float_array(self.est.P_hat,
                                                ('decision', 'state', 'next_state')))
        if sol is not None:
            self.publish_strategy(tuple(int(k) for k in sol.strategy), force)
        self.publish_diagnostics()

    def publish_strategy(self, strategy, force=False):
        if self.require_identifiable and not self.est.identifiable():
            return
        if strategy == self.strategy and not force:
            return
        old, self.strategy = self.strategy, strategy
        self.strategy_pub.publish(strategy_msg(strategy))
        self.get_logger().info(
            f'strategy {describe_strategy(strategy, self.states, self.decisions)} after '
            f'{self.est.presentations} presentations'
            + ('' if old is None or old == strategy else
               f' (was {describe_strategy(old, self.states, self.decisions)})'))

    def publish_diagnostics(self):
        est, sol = self.est, self.solution
        ok = est.identifiable()
        unvisited = [f'{self.states[i]}/{self.decisions[k]}' for i, k in est.unvisited()]
        status = DiagnosticStatus(
            level=DiagnosticStatus.OK if ok else DiagnosticStatus.WARN,
            name=f'{self.get_fully_qualified_name()}: inverse problem',
            hardware_id='bumper_mdp',
            message='strategy identifiable' if ok else
            f'{len(unvisited)} (state, decision) pairs not seen yet')
        values = {'presentations': est.presentations, 'identifiable': ok,
                  'unvisited': ', '.join(unvisited) or 'none',
                  'covariance_trace': f'{est.covariance_trace:.6g}',
                  'regressor': est.regressor, 'forgetting': est.forgetting}
        if sol is not None:
            values['strategy'] = describe_strategy(sol.strategy, self.states, self.decisions)
            values['mean_payoff_estimate'] = f'{sol.mean_payoff:.6g}'
        status.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
        msg = DiagnosticArray(status=[status])
        msg.header.stamp = self.get_clock().now().to_msg()
        self.diag_pub.publish(msg)

    # -- services ------------------------------------------------------------------------
    def on_reset(self, request, response):
        self.reset_state()
        self.save()
        response.success, response.message = True, 'estimator reset'
        self.publish_diagnostics()
        return response

    def on_save(self, request, response):
        if not self.checkpoint:
            response.success, response.message = False, 'no checkpoint parameter set'
            return response
        self.save()
        response.success, response.message = True, f'saved to {self.checkpoint}'
        return response

    def on_publish_strategy(self, request, response):
        if self.solve() is None or (self.require_identifiable and
                                    not self.est.identifiable()):
            response.success, response.message = False, 'no identifiable strategy yet'
            return response
        self.publish_strategy(tuple(int(k) for k in self.solution.strategy), force=True)
        response.success = True
        response.message = describe_strategy(self.strategy, self.states, self.decisions)
        return response


def main(args=None):
    """Run the learner node."""
    run(Learner, args)


if __name__ == '__main__':
    main()
