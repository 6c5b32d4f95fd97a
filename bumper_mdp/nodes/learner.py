"""
``learner``: the online inverse problem, then the direct problem on its estimates.

Subscribes to ``presentations`` (std_msgs/String, JSON, reliable, transient local,
depth 1000): the recorder's presentations, named by ``session``, ``run`` and
``index``. What becomes of each (learned, repeat, gap, refused, held back) is
:class:`bumper_mdp.mdp.session.LearningSession`'s, logged here.

Publishes after each update, at most every ``publish_period`` s, all latched:
``strategy`` (or with ``discover`` ``reaction_strategy``), ``best_strategy``,
``payoff_estimates``, ``transition_estimates``, ``confidence``, ``near_confidence``,
``near_optimal``, ``mean_payoff_interval``, ``next_demonstration``, ``learned_presentations`` (the
recorders' acknowledgement), and ``/diagnostics`` once a second too. Their layouts
are :mod:`bumper_mdp.nodes.messages`'; docs/interfaces.md has the whole contract.
The strategy is published once identifiable, or confident (``publish_when``), and
only when it changes or on ``~/publish_strategy``.

Services (std_srvs/Trigger): ``~/reset``, ``~/save``, ``~/publish_strategy``.
Durability (``checkpoint``): each presentation is journalled (fsynced) before it is
learned, a snapshot is written every ``snapshot_every`` and on stop, and a start
replays the journal after the snapshot; ``prime_files`` teach a new learner.
"""

import json
import time

from diagnostic_msgs.msg import DiagnosticArray
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.node import Node
from std_msgs.msg import Float64, Float64MultiArray, Int32MultiArray, String
from std_srvs.srv import Trigger

from bumper_mdp.io.errors import bytes_over, InputError
from bumper_mdp.io.presentations import load_obj
from bumper_mdp.mdp.model import describe_strategy
from bumper_mdp.nodes.common import (
    declare_settings, LATCHED_QOS, PRESENTATIONS_QOS, rejected, run, STREAM_QOS, subscribe)
from bumper_mdp.nodes.learner_parameters import (
    declare_choices, declare_learning, LearnerNodeSettings, NODE)
from bumper_mdp.nodes.messages import (
    diagnostic_array, float_array, labelled_array, reactions_msg, strategies_msg,
    strategy_msg)
from bumper_mdp.robot.learning import OnlineLearner


class Learner(Node):
    """Learns from each presentation received and publishes the best strategy."""

    def __init__(self, **kwargs):
        super().__init__('learner', **kwargs)
        self.core = OnlineLearner(declare_learning(self), self.get_logger())
        self.states, self.decisions = self.core.settings.states, self.core.settings.decisions
        self.own = own = declare_settings(self, LearnerNodeSettings, NODE)
        declare_choices(self, self.core, self.mark_dirty)
        self.dirty, self.last_publish = False, -1e9
        self.last_diagnostics = None  # the DiagnosticArray published last
        pub = self.create_publisher
        self.reaction_pub = pub(Float64MultiArray, 'reaction_strategy', LATCHED_QOS)
        self.best_pub = pub(Int32MultiArray, 'best_strategy', LATCHED_QOS)
        self.confidence_pub = pub(Float64, 'confidence', LATCHED_QOS)
        self.near_pub = pub(Float64, 'near_confidence', LATCHED_QOS)
        self.near_optimal_pub = pub(Int32MultiArray, 'near_optimal', LATCHED_QOS)
        self.interval_pub = pub(Float64MultiArray, 'mean_payoff_interval', LATCHED_QOS)
        self.hint_pub = pub(Int32MultiArray, 'next_demonstration', LATCHED_QOS)
        self.strategy_pub = pub(Int32MultiArray, 'strategy', LATCHED_QOS)
        self.payoff_pub = pub(Float64MultiArray, 'payoff_estimates', LATCHED_QOS)
        self.transition_pub = pub(Float64MultiArray, 'transition_estimates', LATCHED_QOS)
        self.diag_pub = pub(DiagnosticArray, '/diagnostics', STREAM_QOS)
        self.ack_pub = pub(String, 'learned_presentations', LATCHED_QOS)
        self.started = False  # priming and recovery publish once, when they are done
        self.core.recover([p for p in own.prime_files if p])
        self.started = True
        subscribe(self, String, 'presentations', self.on_presentation, PRESENTATIONS_QOS,
                  event_callbacks=SubscriptionEventCallbacks(message_lost=self.on_lost))
        self.create_service(Trigger, '~/reset', self.on_reset)
        self.create_service(Trigger, '~/save', self.on_save)
        self.create_service(Trigger, '~/publish_strategy', self.on_publish_strategy)
        # For people and for batching, not for control: on the wall clock whatever
        # use_sim_time says (on sim time they would fire at the simulation's speed-up).
        wall = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(1.0, self.report, clock=wall)
        self.create_timer(0.05, self.publish_if_dirty, clock=wall)
        if self.est.presentations:
            self.publish_all(force=True)

    def mark_dirty(self):
        """Note that what is published has changed (published within ``publish_period``)."""
        self.dirty = True

    @property
    def est(self):
        """Return the estimator of this learner's session."""
        return self.core.est

    @property
    def session(self):
        """Return this learner's learning session."""
        return self.core.session

    @property
    def discovery(self):
        """Return what reaction discovery learned (None without ``discover``)."""
        return self.core.discovery

    # -- input ---------------------------------------------------------------------------
    def on_presentation(self, msg):
        """Validate, drop repeats, journal, learn; a bad message changes nothing."""
        size = bytes_over(msg.data, self.own.max_message_bytes)
        if size is not None:
            raise InputError('presentations.data', f'{size} bytes',
                             f'longer than max_message_bytes ({self.own.max_message_bytes})')
        self.take(load_obj(msg.data), line=msg.data)

    def take(self, obj, line=None, journal=True):
        """Learn one decoded presentation object, unless it is a repeat; publish."""
        out = self.core.take(obj, line, journal)
        if out.kind not in ('repeat', 'refused'):
            self.dirty = True
            if journal and self.started:
                self.publish_if_dirty()
        return out

    def on_lost(self, info):
        """Count messages the middleware reports lost (a reader that fell behind)."""
        self.session.counts['lost'] += info.total_count_change
        self.get_logger().warn(f'{info.total_count_change} presentation messages lost by '
                               'the middleware')

    # -- output --------------------------------------------------------------------------
    def publish_if_dirty(self):
        """Publish what changed, at most every ``publish_period`` seconds."""
        if self.dirty and time.monotonic() - self.last_publish >= self.own.publish_period:
            self.publish_all()

    def publish_all(self, force=False):
        """Publish the estimates, the belief, what is new to run and the acknowledgements."""
        self.dirty, self.last_publish = False, time.monotonic()
        out = self.core.update(force)
        b = out.belief
        if b is not None:
            self.confidence_pub.publish(Float64(data=b.confidence))
            self.near_pub.publish(Float64(data=b.near_confidence))
            self.near_optimal_pub.publish(strategies_msg((b.strategy, *b.ties),
                                                         len(self.states)))
            self.interval_pub.publish(labelled_array(Float64MultiArray, list(b.interval),
                                                     [('bound', 2)]))
            self.hint_pub.publish(strategy_msg(b.next_demonstration))
        self.payoff_pub.publish(float_array(self.est.r_hat, ('decision', 'state')))
        self.transition_pub.publish(float_array(self.est.P_hat,
                                                ('decision', 'state', 'next_state')))
        if out.best is not None:
            self.best_pub.publish(strategy_msg(out.best))
        if out.strategy is not None:
            self.strategy_pub.publish(strategy_msg(out.strategy))
        if out.reactions is not None:
            self.reaction_pub.publish(reactions_msg(out.reactions))
        self.ack_pub.publish(String(data=json.dumps(self.core.acknowledgements(),
                                                    separators=(',', ':'))))
        self.publish_diagnostics()

    def report(self):
        """
        Publish ``/diagnostics`` once a second, the last message again while one waits.

        Taken but not yet published (``publish_period``), a presentation is counted
        while the belief, strategy and estimates are still those before it: each
        message says what the learner published, all of it from one update.
        """
        if self.dirty and self.last_diagnostics is not None:
            self.last_diagnostics.header.stamp = self.get_clock().now().to_msg()
            self.diag_pub.publish(self.last_diagnostics)
        else:
            self.publish_diagnostics()

    def publish_diagnostics(self):
        """Publish what it learned, refused and believes, on ``/diagnostics``."""
        values = self.core.diagnostics(sum(rejected(self).values()))
        self.last_diagnostics = diagnostic_array(
            f'{self.get_fully_qualified_name()}: inverse problem', *self.core.status(),
            values, self.get_clock().now().to_msg())
        self.diag_pub.publish(self.last_diagnostics)

    # -- services ------------------------------------------------------------------------
    def on_reset(self, request, response):
        """Forget everything; the old journal is kept beside the new one."""
        response.success, response.message = self.core.forget()
        if response.success:
            self.dirty, self.last_publish, self.last_diagnostics = False, -1e9, None
            self.publish_diagnostics()
        return response

    def on_save(self, request, response):
        """Write a snapshot now."""
        why = self.core.save()
        response.success = why is None
        response.message = why or f'saved to {self.core.settings.checkpoint}'
        return response

    def on_publish_strategy(self, request, response):
        """Publish the strategy (or the reactions) again, or say what holds it back."""
        if self.discovery is not None:
            angles = self.core.reactions_to_publish(force=True)
            if angles is not None:
                self.reaction_pub.publish(reactions_msg(angles))
            response.success = angles is not None
            response.message = 'published reaction_strategy' if response.success else \
                'no step with a turn and a payoff learned yet'
            return response
        strategy, why = self.core.runnable()
        if why is None:
            self.strategy_pub.publish(strategy_msg(self.core.strategy_to_publish(
                strategy, force=True)))
        response.success = why is None
        response.message = why or describe_strategy(strategy, self.states, self.decisions)
        return response

    def destroy_node(self):
        """Write a last snapshot, so the next start replays nothing."""
        self.core.close()
        return super().destroy_node()


def main(args=None):
    """Run the learner node."""
    return run(Learner, args)


if __name__ == '__main__':
    main()
