"""
``learner``: the online inverse problem, then the direct problem on its estimates.

Subscribes:
  ``presentations`` (std_msgs/String, reliable, transient local, depth 1000): JSON
  presentations from the recorder, named by ``session``, ``run`` and ``index``, with
  the payoff of each step where the recorder measured one (``step_payoffs``).
  What becomes of each (repeat, gap, refused, held back) is
  :class:`bumper_mdp.core.session.LearningSession`'s, logged here.
Publishes (at most every ``publish_period`` s, at once when the last was longer ago):
  ``strategy`` (std_msgs/Int32MultiArray, latched): dim ``state``, 0-based decisions:
  what the executor must run, chosen by ``exploration`` (``none``: the estimates'
  optimum, the paper's rule; ``thompson``: the optimum of one posterior sample,
  drawn anew after each update, its spread ``thompson_scale`` of the posterior's;
  ``epsilon``: a random pure strategy with probability ``epsilon``, else the optimum);
  only when it changes, or on ``~/publish_strategy``.
  ``best_strategy`` (std_msgs/Int32MultiArray, latched, dim ``state``): what the
  learner believes best, the estimates' optimum, whatever is explored.
  ``payoff_estimates`` (std_msgs/Float64MultiArray, latched): dims ``decision`` x
  ``state``, ``r_hat[k, i]``; ``transition_estimates``: dims ``decision`` x ``state``
  x ``next_state``, ``P_hat[k, i, j]``.
  ``confidence`` (std_msgs/Float64, latched): posterior probability that the
  estimates' optimum is the true optimum. ``mean_payoff_interval``
  (std_msgs/Float64MultiArray, latched): one dim ``bound`` of size 2, the 90% credible
  interval ``[lo, hi]`` of that strategy's mean payoff per step.
  ``next_demonstration`` (std_msgs/Int32MultiArray, latched, dim ``state``, 0-based):
  the strategy the operator should demonstrate next.
  ``/diagnostics`` (diagnostic_msgs/DiagnosticArray): what it learned, what it
  refused, dropped or held back, and why; its confidence and suggestion.
  ``learned_presentations`` (std_msgs/String, latched): JSON, per source
  (``session#run``) ``taken`` (presentations taken, repeats not counted), ``last``
  (the highest index) and ``missing`` (indices below it never taken): the
  acknowledgement a recorder measures its backlog by.
  With ``discover``: ``reaction_strategy`` (std_msgs/Float64MultiArray, latched,
  dim ``state``): the turn (rad) to run per state, instead of ``strategy``.
The strategy is published once identifiable (``publish_when: identifiable``) or once
the confidence reaches ``confidence_threshold`` (``publish_when: confident``); while
it explores (``exploration`` not ``none``, the default ``thompson``) it need not be
identifiable: with ``publish_when: identifiable`` from the first presentation on.
Services (std_srvs/Trigger): ``~/reset``, ``~/save``, ``~/publish_strategy``.
Durability (``checkpoint``): every presentation taken is appended to the journal
``<checkpoint stem>.journal.jsonl`` (fsynced) before it is learned; a snapshot
``checkpoint`` is written every ``snapshot_every`` presentations and on stop. On
start the snapshot is loaded and the journal after it replayed; ``prime_files``
(JSONL or rosbag2) teach it a priori when there is neither.
"""

import json
import os
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
import numpy as np
from numpy.linalg import LinAlgError
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.event_handler import SubscriptionEventCallbacks
from std_msgs.msg import Float64, Float64MultiArray, Int32MultiArray, String
from std_srvs.srv import Trigger

from bumper_mdp.core.closed_loop import (DEFAULT_EXPLORATION, explore, EXPLORATION,
                                         THOMPSON_SCALE)
from bumper_mdp.core.direct import METHODS
from bumper_mdp.core.discovery import (
    DEFAULT_RANGE, DEFAULT_RESOLUTION, DEFAULT_TRIAL_SHARE, Discovery, ReactionSpace)
from bumper_mdp.core.errors import bytes_over, InputError, loggable, MultichainError, shown
from bumper_mdp.core.inverse import DEFAULT_GATE, DEFAULT_REGRESSOR, REGRESSORS
from bumper_mdp.core.journal import (
    CheckpointLock, checkpoint_path, Journal, journal_path, read_snapshot, replay,
    write_snapshot)
from bumper_mdp.core.model import describe_strategy
from bumper_mdp.core.reactions import describe_reactions, reaction_name
from bumper_mdp.core.posterior import belief, belief_rng, SAMPLES
from bumper_mdp.core.presentations import load_obj, presentation_from_obj, presentation_id
from bumper_mdp.core.session import LearningSession, STEP_PAYOFFS
from bumper_mdp.nodes.common import (
    declare, declare_names, float_array, labelled_array, LATCHED_QOS, PRESENTATIONS_QOS,
    reactions_msg, rejected, run, strategy_msg, STREAM_QOS, subscribe)

PUBLISH_WHEN = ('identifiable', 'confident')

SNAPSHOT_FORMAT = 'bumper_mdp.learner/2'


class Learner(Node):
    """Learns from each presentation received and publishes the best strategy."""

    def __init__(self, **kwargs):
        super().__init__('learner', **kwargs)
        self.states, self.decisions = declare_names(self)
        self.regressor = declare(self, 'regressor', DEFAULT_REGRESSOR, 'payoff regressor',
                                 read_only=True, choices=REGRESSORS)
        self.forgetting = declare(self, 'forgetting', 1.0, 'RLS and count forgetting '
                                  'factor (1: none)', read_only=True, float_range=(0.5, 1.0))
        self.prior = declare(self, 'prior', 1.0, 'Dirichlet pseudo-count per row of P_hat',
                             read_only=True, float_range=(1e-6, 1e6))
        self.gate = declare(self, 'outlier_gate', DEFAULT_GATE, 'hold back a presentation '
                            'whose payoff is this many predicted standard deviations off '
                            '(0: never)', read_only=True, float_range=(0.0, 1e6))
        self.step_payoffs = declare(self, 'step_payoffs', 'use', "'use': learn each "
                                    "step's payoff where a presentation has one; 'ignore': "
                                    'the totals only, as the paper', read_only=True,
                                    choices=STEP_PAYOFFS)
        self.world = declare(self, 'world', '', 'what it learns about, e.g. '
                             'room:l_shaped@<hash> (the launch and the demo set it); a '
                             'checkpoint saved for another world is refused (empty: not '
                             'checked)', read_only=True)
        self.checkpoint = checkpoint_path(declare(
            self, 'checkpoint', '', 'snapshot file; the journal is beside it; $ROS_HOME '
            '(~/.ros unless set), ~ and {world} (the world as a file name) are expanded '
            '(empty: nothing is saved)', read_only=True), self.world)
        self.snapshot_every = declare(self, 'snapshot_every', 500, 'presentations between '
                                      'snapshots', read_only=True, int_range=(1, 10**9))
        self.max_bytes = declare(self, 'max_message_bytes', 1_000_000, 'longest '
                                 'presentation message taken', read_only=True,
                                 int_range=(100, 2**31 - 1))
        self.publish_period = declare(self, 'publish_period', 0.05, 'shortest time between '
                                      'two publications of the estimates (s)',
                                      float_range=(0.0, 10.0),
                                      apply=lambda v: setattr(self, 'publish_period', v))
        prime = declare(self, 'prime_files', [''], 'presentations JSONL or rosbag2 to learn '
                        'from at start, when there is no checkpoint', read_only=True)
        self.require_identifiable = declare(
            self, 'require_identifiable', True, 'publish a strategy only once every '
            '(state, decision) pair has been seen', apply=self._setter('require_identifiable'))
        self.method = declare(self, 'solver', 'policy-iteration', 'direct problem solver',
                              read_only=True, choices=METHODS)
        self.publish_when = declare(self, 'publish_when', 'identifiable', 'publish the '
                                    'strategy once', choices=PUBLISH_WHEN,
                                    apply=self._setter('publish_when'))
        self.threshold = declare(self, 'confidence_threshold', 0.95, 'confidence needed '
                                 'with publish_when: confident', float_range=(0.0, 1.0),
                                 apply=self._setter('threshold'))
        self.samples = declare(self, 'posterior_samples', SAMPLES, 'posterior samples per '
                               'belief', read_only=True, int_range=(10, 100_000))
        self.seed = declare(self, 'seed', 0, 'seed of the posterior samples (with the '
                            'count learned: the same beliefs as bumper-mdp learn)',
                            read_only=True, int_range=(0, 2**31 - 1))
        self.exploration = declare(self, 'exploration', DEFAULT_EXPLORATION, 'what the '
                                   'executor runs after each update', choices=EXPLORATION,
                                   apply=self._setter('exploration'))
        self.epsilon = declare(self, 'epsilon', 0.1, 'probability of a random strategy '
                               'with exploration: epsilon', float_range=(0.0, 1.0),
                               apply=self._setter('epsilon'))
        self.thompson_scale = declare(
            self, 'thompson_scale', THOMPSON_SCALE, "spread of Thompson sampling's "
            "posterior sample, a share of the posterior's (1: the posterior itself; less "
            'explores less)', float_range=(0.01, 1.0), apply=self._setter('thompson_scale'))
        self.discover = declare(self, 'discover', False, 'reaction discovery: learn each '
                                'step at the turn driven, propose reactions never shown '
                                'and publish reaction_strategy instead of strategy',
                                read_only=True)
        span = declare(self, 'reaction_range', list(DEFAULT_RANGE), 'reaction space: '
                       'turns of [smallest, largest] rad either way', read_only=True)
        if len(span) != 2:
            raise InputError('reaction_range', list(span), 'must be [smallest, largest]')
        resolution = declare(self, 'reaction_resolution', DEFAULT_RESOLUTION, 'reaction '
                             'space: rad between two candidate turns', read_only=True)
        listed = declare(self, 'reaction_angles', Parameter.Type.DOUBLE_ARRAY, 'reaction '
                         'space as a list of turns (rad, + = left); unset: reaction_range '
                         'and reaction_resolution', read_only=True)
        self.space = ReactionSpace.from_list(listed) if listed is not None else \
            ReactionSpace.from_range(span[0], span[1], resolution)
        self.trial_share = declare(self, 'max_trial_share', DEFAULT_TRIAL_SHARE, 'share of '
                                   'bumps reaction discovery may spend on trials',
                                   float_range=(0.0, 1.0), apply=self.set_trial_share)
        self.reaction_pub = self.create_publisher(Float64MultiArray, 'reaction_strategy',
                                                  LATCHED_QOS)
        self.best = None
        self.best_pub = self.create_publisher(Int32MultiArray, 'best_strategy', LATCHED_QOS)
        self.confidence_pub = self.create_publisher(Float64, 'confidence', LATCHED_QOS)
        self.interval_pub = self.create_publisher(Float64MultiArray, 'mean_payoff_interval',
                                                  LATCHED_QOS)
        self.hint_pub = self.create_publisher(Int32MultiArray, 'next_demonstration',
                                              LATCHED_QOS)
        self.strategy_pub = self.create_publisher(Int32MultiArray, 'strategy', LATCHED_QOS)
        self.payoff_pub = self.create_publisher(Float64MultiArray, 'payoff_estimates',
                                                LATCHED_QOS)
        self.transition_pub = self.create_publisher(Float64MultiArray,
                                                    'transition_estimates', LATCHED_QOS)
        self.diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics', STREAM_QOS)
        self.ack_pub = self.create_publisher(String, 'learned_presentations', LATCHED_QOS)
        self.journal = self.lock = None
        self.reset_state()
        self.started = False  # priming and recovery publish once, when they are done
        try:
            self.recover([p for p in prime if p])
        except BaseException:
            if self.lock is not None:  # refused at start: the checkpoint is free again
                self.lock.release()
            raise
        self.started = True
        subscribe(self, String, 'presentations', self.on_presentation, PRESENTATIONS_QOS,
                  event_callbacks=SubscriptionEventCallbacks(message_lost=self.on_lost))
        self.create_service(Trigger, '~/reset', self.on_reset)
        self.create_service(Trigger, '~/save', self.on_save)
        self.create_service(Trigger, '~/publish_strategy', self.on_publish_strategy)
        # For people and for batching, not for control: on the wall clock whatever
        # use_sim_time says (on sim time at 100x, the 20 Hz one fired 2,000 times a second).
        wall = Clock(clock_type=ClockType.STEADY_TIME)
        self.create_timer(1.0, self.publish_diagnostics, clock=wall)
        self.create_timer(0.05, self.publish_if_dirty, clock=wall)
        if self.est.presentations:
            self.publish_all(force=True)

    def reset_state(self):
        """Start a new estimator with nothing learned, and fresh counters."""
        self.session = LearningSession(
            len(self.states), len(self.decisions), self.step_payoffs,
            regressor=self.regressor, forgetting=self.forgetting, prior=self.prior,
            gate=self.gate, keep_history=False)
        self.best = None
        self.strategy = None    # last published
        self.solution = None
        self.belief = None      # the posterior's Belief after the last update
        self.dirty, self.last_publish = False, -1e9
        self.since_snapshot = 0
        self.discovery = Discovery(len(self.states), self.space, self.trial_share) \
            if self.discover else None
        self.trial = None      # (state, candidate) of the trial last asked for
        self.reactions = None  # the reaction strategy last published

    def set_trial_share(self, value):
        """Apply ``max_trial_share`` from the next choice on."""
        self.trial_share = value
        if self.discovery is not None:
            self.discovery.max_trial_share = value

    def _setter(self, name):
        """Apply a runtime parameter at once: the next publication takes it into account."""
        def apply(value):
            setattr(self, name, value)
            self.dirty = True
        return apply

    # -- persistence ---------------------------------------------------------------------
    def recover(self, prime):
        """Load the snapshot, replay the journal after it; else prime from files."""
        if not self.checkpoint:
            self.prime(prime)
            return
        self.lock = CheckpointLock(self.checkpoint)  # before anything is read
        path = journal_path(self.checkpoint)
        offset = 0
        if os.path.exists(self.checkpoint):
            offset = self.load(read_snapshot(self.checkpoint, SNAPSHOT_FORMAT))
        replayed = 0
        for line, _ in replay(path, offset):
            try:
                self.take(load_obj(line), journal=False)
                replayed += 1
            except InputError as e:
                self.get_logger().warn(f'journal line refused again: {e}')
        self.journal = Journal(path)
        if offset or replayed:
            self.get_logger().info(f'resumed from {self.checkpoint} and {replayed} journal '
                                   f'lines after it: {self.est.presentations} presentations')
        else:
            self.prime(prime)
        if replayed:
            self.save()

    def load(self, data):
        """Take a snapshot's state; returns the journal offset it covers."""
        try:
            if data.get('states') != list(self.states) or \
                    data.get('decisions') != list(self.decisions):
                raise InputError('checkpoint', self.checkpoint, 'was written for other '
                                 f'states or decisions ({shown(data.get("states"))}, '
                                 f'{shown(data.get("decisions"))})')
            saved = data.get('world') or ''
            if saved and self.world and saved != self.world:
                raise InputError('checkpoint', self.checkpoint, f"learned world '{saved}', "
                                 f"not this learner's '{self.world}': give it a checkpoint "
                                 'of its own (the default has {world} in it)')
            offset = int(data['journal_offset'])
        except (KeyError, TypeError, ValueError, AttributeError) as e:
            raise InputError('checkpoint', self.checkpoint, f'malformed: {e}') from None
        if offset < 0:
            raise InputError('checkpoint: journal_offset', offset, 'must be >= 0')
        session = LearningSession.from_dict(data, len(self.states), len(self.decisions),
                                            self.step_payoffs)
        if self.discovery is not None and data.get('discovery') is not None:
            self.discovery.load(data['discovery'])
        self.session = session
        return offset

    def save(self):
        """Write a snapshot (atomic) covering the journal so far."""
        if not self.checkpoint:
            return
        write_snapshot(self.checkpoint, {
            'format': SNAPSHOT_FORMAT, 'states': list(self.states),
            'decisions': list(self.decisions), 'world': self.world,
            'journal_offset': self.journal.offset if self.journal else 0,
            **self.session.to_dict(),
            **({'discovery': self.discovery.to_dict()} if self.discovery else {})})
        self.since_snapshot = 0

    def prime(self, files):
        """Learn from presentation files (journalled like any other)."""
        from bumper_mdp.bag import read_presentations
        from bumper_mdp.core.presentations import presentation_to_obj
        for path in files:
            ps, errors = read_presentations(path, self.states, self.decisions)
            for e in errors:
                self.get_logger().warn(f'prime: skipped {e}')
            for n, p in enumerate(ps):
                obj = presentation_to_obj(p, self.states, self.decisions)
                obj.update(session=f'prime:{path}', index=n)
                self.take(obj)
            self.get_logger().info(f'primed from {path}: {len(ps)} presentations')
        if files:
            self.save()

    # -- learning ------------------------------------------------------------------------
    def on_presentation(self, msg):
        """Validate, drop repeats, journal, learn; a bad message changes nothing."""
        size = bytes_over(msg.data, self.max_bytes)
        if size is not None:
            raise InputError('presentations.data', f'{size} bytes',
                             f'longer than max_message_bytes ({self.max_bytes})')
        self.take(load_obj(msg.data), line=msg.data)

    def take(self, obj, line=None, journal=True):
        """Learn one decoded presentation object, unless it is a repeat."""
        p = presentation_from_obj(obj, self.states, self.decisions)
        source, index = presentation_id(obj)  # on the topic a presentation is named
        log = self.get_logger() if journal else None

        def write():
            if journal and self.journal is not None:
                self.journal.append(line if line is not None else
                                    json.dumps(obj, separators=(',', ':')))

        out = self.session.offer(p, write)
        if log is not None:
            if out.kind == 'repeat':
                log.info(loggable(f'repeat dropped: {source} index {index}'))
            if out.skipped:
                log.warn(loggable(f'gap: {source} skipped {out.skipped} presentations '
                                  f'before index {index}'))
            if out.kind == 'refused':
                log.warn(loggable(f'presentation {source} {index} refused: {out.why}'))
            elif out.kind == 'held':
                log.warn(loggable(f'presentation {source} {index} held back: payoff '
                                  f'{p.payoff:.6g} is {out.z:.1f} standard deviations '
                                  'from the prediction'))
            elif out.kind == 'change':
                log.warn(f'the world changed: {self.est.change_window} implausible '
                         'presentations in a row; posterior widened')
        if out.kind in ('repeat', 'refused'):
            return
        if self.discovery is not None and p.turns is not None and p.step_payoffs is not None:
            self.discovery.learn(p.states, p.turns, p.step_payoffs, self.trial)
        self.since_snapshot += 1
        self.dirty = True
        if journal:
            if self.since_snapshot >= self.snapshot_every:
                self.save()
            if self.started:
                self.publish_if_dirty()

    @property
    def est(self):
        """Return the estimator of this learner's session."""
        return self.session.est

    def on_lost(self, info):
        """Count messages the middleware reports lost (a reader that fell behind)."""
        self.session.counts['lost'] += info.total_count_change
        self.get_logger().warn(f'{info.total_count_change} presentation messages lost by '
                               'the middleware')

    # -- output --------------------------------------------------------------------------
    def publish_if_dirty(self):
        """Publish what changed, at most every ``publish_period`` seconds."""
        if self.dirty and time.monotonic() - self.last_publish >= self.publish_period:
            self.publish_all()

    def solve(self):
        try:
            self.solution = self.est.solve(self.method)
        except (MultichainError, InputError) as e:
            self.get_logger().warn(f'direct problem not solved: {e}')
            self.solution = None
        return self.solution

    def publish_all(self, force=False):
        self.dirty, self.last_publish = False, time.monotonic()
        sol = self.solve()
        self.publish_belief()
        self.payoff_pub.publish(float_array(self.est.r_hat, ('decision', 'state')))
        self.transition_pub.publish(float_array(self.est.P_hat,
                                                ('decision', 'state', 'next_state')))
        if sol is not None:
            best = tuple(int(k) for k in sol.strategy)
            if best != self.best:
                self.best = best
                self.best_pub.publish(strategy_msg(best))
            if self.discovery is None:
                self.publish_strategy(self.to_run(best), force)
        if self.discovery is not None:
            self.publish_reactions(force)
        self.publish_acknowledgements()
        self.publish_diagnostics()

    def publish_acknowledgements(self):
        """Say, per source, how many presentations were taken: a recorder sees its backlog."""
        acks = {source: {'taken': s.count, 'last': s.last, 'missing': s.missing()}
                for source, s in self.session.seen.items()}
        self.ack_pub.publish(String(data=json.dumps(acks, separators=(',', ':'))))

    def publish_reactions(self, force=False):
        """Publish the reaction strategy discovery chooses: the incumbent, or one trial."""
        d = self.discovery
        rng = np.random.default_rng([self.seed, self.est.presentations, 2])
        expected = d.bumps / max(self.est.presentations, 1)
        try:
            f, self.trial = d.choose(rng, expected)
        except (LinAlgError, ValueError) as e:
            self.get_logger().warn(f'reaction discovery failed, running the incumbent: {e}')
            f, self.trial = d.incumbent(), None
        if f is None:
            return False
        angles = d.angles(f)
        if angles == self.reactions and not force:
            return True
        self.reactions = angles
        self.reaction_pub.publish(reactions_msg(angles))
        self.get_logger().info(f'reaction strategy ({describe_reactions(angles, self.states)})'
                               f' after {self.est.presentations} presentations'
                               + (f', a trial in {self.states[self.trial[0]]}'
                                  if self.trial else ''))
        return True

    def to_run(self, best):
        """Return the strategy the executor runs now, by ``exploration``."""
        if self.exploration == 'none':
            return best
        rng = np.random.default_rng([self.seed, self.est.presentations, 1])
        try:
            return explore(self.est, self.exploration, rng, self.epsilon, self.method, best,
                           self.thompson_scale)
        except (LinAlgError, ValueError) as e:
            self.get_logger().warn(f'exploration failed, running the optimum: {e}')
            return best

    def publish_belief(self):
        """Confidence, interval and hint, from the samples of this many presentations."""
        try:
            self.belief = belief(self.est, belief_rng(self.seed, self.est), self.samples,
                                 self.method)
        except (LinAlgError, ValueError) as e:
            self.get_logger().warn(f'posterior not computed: {e}')
            self.belief = None
        b = self.belief
        if b is None:
            return
        self.confidence_pub.publish(Float64(data=b.confidence))
        self.interval_pub.publish(labelled_array(Float64MultiArray, list(b.interval),
                                                 [('bound', 2)]))
        self.hint_pub.publish(strategy_msg(b.next_demonstration))

    def held_back(self):
        """
        Return why the strategy may not be published yet, or None if it may.

        It must be identifiable, and confident enough. While it explores
        (``exploration`` not ``none``) it need not be identifiable: running what it is
        unsure of is how it gets sure. ``publish_when: confident`` holds it back
        whatever the exploration. With nothing learned there is nothing to publish.
        """
        if not self.est.presentations:
            return 'nothing learned yet'
        if self.publish_when == 'confident' and not (
                self.belief is not None and self.belief.confidence >= self.threshold):
            return 'not confident enough yet'
        if self.exploration == 'none' and self.require_identifiable and \
                not self.est.identifiable():
            return 'no identifiable strategy yet'
        return None

    def publish_strategy(self, strategy, force=False):
        if self.held_back() is not None:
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
                  'noise_sd': f'{est.s2 ** 0.5:.6g}',
                  'regressor': est.regressor, 'forgetting': est.forgetting,
                  'rejected': sum(rejected(self).values()),
                  'held_back_now': len(est.held), 'outliers': est.outliers,
                  'changes': est.changes, 'sources': len(self.session.seen),
                  'missing': self.session.missing, 'step_payoffs': self.step_payoffs,
                  'learned_steps': est.step_observations,
                  'learned_totals': est.total_observations,
                  'step_correlation': f'{est.step_correlation:.3g}', **self.session.counts}
        if self.belief is not None:
            b = self.belief
            values['confidence'] = f'{b.confidence:.4g}'
            values['mean_payoff_interval'] = f'{b.interval[0]:.6g} .. {b.interval[1]:.6g}'
            values['next_demonstration'] = describe_strategy(
                b.next_demonstration, self.states, self.decisions)
        values['exploration'] = self.exploration
        if self.strategy is not None:
            values['running'] = describe_strategy(self.strategy, self.states, self.decisions)
        if sol is not None:
            values['strategy'] = describe_strategy(sol.strategy, self.states, self.decisions)
            values['mean_payoff_estimate'] = f'{sol.mean_payoff:.6g}'
        if self.discovery is not None:
            values.update(self.discovery_values())
        status.values = [KeyValue(key=k, value=str(v)) for k, v in values.items()]
        msg = DiagnosticArray(status=[status])
        msg.header.stamp = self.get_clock().now().to_msg()
        self.diag_pub.publish(msg)

    def discovery_values(self):
        """Return what reaction discovery believes and tries, for people."""
        d = self.discovery
        out = {'reaction_steps': d.bumps, 'reaction_trial_steps': d.trial_bumps}
        if self.reactions is not None:
            out['reactions_running'] = describe_reactions(self.reactions, self.states)
            out['reaction_trial'] = 'none' if self.trial is None else \
                f'{self.states[self.trial[0]]} -> ' \
                f'{reaction_name(self.space.angles[self.trial[1]])}'
        inc = d.incumbent() if d.bumps else None
        if inc is not None:
            out['reactions_best'] = describe_reactions(d.angles(inc), self.states)
            out['reactions_best_mean_payoff'] = f'{d.value(inc):.4g}'
        for i, tried in enumerate(d.summary() if d.bumps else []):
            tried.sort(key=lambda t: -t[2])
            out[f'reactions_tried[{self.states[i]}]'] = '; '.join(
                f'{reaction_name(a)} {n} steps {mean:.3g}+-{sd:.2g}'
                + (' retired' if retired else '') for a, n, mean, sd, retired in tried)
        return out

    # -- services ------------------------------------------------------------------------
    def on_reset(self, request, response):
        """Forget everything; the old journal is kept beside the new one."""
        self.reset_state()
        if self.journal is not None:
            self.journal.close()
            old = f'{self.journal.path}.{time.strftime("%Y%m%d_%H%M%S")}.reset'
            os.replace(self.journal.path, old)
            self.journal = Journal(self.journal.path)
            response.message = f'estimator reset; old journal kept as {old}'
        else:
            response.message = 'estimator reset'
        self.save()
        response.success = True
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
        if self.discovery is not None:
            response.success = self.publish_reactions(force=True)
            response.message = 'published reaction_strategy' if response.success else \
                'no step with a turn and a payoff learned yet'
            return response
        solved = self.solve() is not None
        why = self.held_back() or (None if solved else 'direct problem not solved (see the log)')
        if why is not None:
            response.success, response.message = False, why
            return response
        self.publish_strategy(self.to_run(tuple(int(k) for k in self.solution.strategy)),
                              force=True)
        response.success = True
        response.message = describe_strategy(self.strategy, self.states, self.decisions)
        return response

    def destroy_node(self):
        """Write a last snapshot, so the next start replays nothing."""
        if self.journal is not None:
            self.save()
            self.journal.close()
            self.journal = None
        if self.lock is not None:
            self.lock.release()
            self.lock = None
        return super().destroy_node()


def main(args=None):
    """Run the learner node."""
    return run(Learner, args)


if __name__ == '__main__':
    main()
