"""
The learner, without ROS: what the ``learner`` node does with presentations and files.

:class:`OnlineLearner` owns a :class:`~bumper_mdp.mdp.session.LearningSession`, the
reaction discovery (``discover``), its files (a
:class:`~bumper_mdp.robot.learner_store.LearnerStore`: snapshot, journal and lock) and
the choices made from what was learned: the estimates' optimum, the strategy to run
by ``exploration``, why a strategy is held back, the posterior's belief, the
reaction strategy, and after each update what is new to publish (:class:`Publication`).
The node declares parameters, converts messages and publishes; it decides nothing of
this itself.

Random draws are seeded by ``seed`` and the count learned, so the same presentations
give the same beliefs and choices wherever they are learned.
"""

from collections import OrderedDict
import dataclasses
from dataclasses import dataclass
import json
from typing import Any, Dict, List, Optional, Tuple

import numpy as np
from numpy.linalg import LinAlgError

from bumper_mdp.io.errors import InputError, loggable, MultichainError, shown
from bumper_mdp.io.presentations import (
    load_obj, PAYOFF_KINDS, Presentation, presentation_from_obj, presentation_id,
    presentation_to_obj)
from bumper_mdp.mdp.direct import Solution
from bumper_mdp.mdp.exploration import DEFAULT_EXPLORATION, explore, held_back, THOMPSON_SCALE
from bumper_mdp.mdp.inverse import DEFAULT_GATE, DEFAULT_REGRESSOR, OnlineEstimator
from bumper_mdp.mdp.model import describe_strategy
from bumper_mdp.mdp.posterior import Belief, belief, belief_rng, SAMPLES, TOLERANCE
from bumper_mdp.mdp.session import LearningSession, Outcome
from bumper_mdp.robot.discovery import DEFAULT_TRIAL_SHARE, Discovery, ReactionSpace
from bumper_mdp.robot.learner_store import LearnerStore, Log, SNAPSHOT_FORMAT
from bumper_mdp.robot.reactions import describe_reactions, reaction_name

#: Fewer bytes than any presentation's journal line has (two states, a decision, a
#: payoff, a session and an index): a snapshot's seen indices are at most its
#: journal offset over this.
MIN_JOURNAL_LINE = 40
#: Sources acknowledged on ``learned_presentations``: those taken from most recently.
ACK_SOURCES = 256
#: When the strategy may first be published.
PUBLISH_WHEN = ('identifiable', 'confident')


@dataclass(frozen=True)
class LearnerSettings:
    """What is fixed for a learner's life (the node's read-only parameters)."""

    states: Tuple[str, ...]
    decisions: Tuple[str, ...]
    step_payoffs: str = 'use'
    regressor: str = DEFAULT_REGRESSOR
    forgetting: float = 1.0
    prior: float = 1.0
    gate: float = DEFAULT_GATE
    method: str = 'policy-iteration'
    samples: int = SAMPLES
    seed: int = 0
    world: str = ''
    checkpoint: str = ''     # expanded already; empty: nothing is saved
    snapshot_every: int = 500
    space: Optional[ReactionSpace] = None  # reaction discovery's candidates, or None
    #: What the payoffs it learns measure: a presentation of another kind is refused,
    #: one that says none (a file's) is taken as this kind, and checked as one.
    payoff_kind: str = 'useful_path'


@dataclass
class Publication:
    """
    What an update gives the node to publish; None where nothing is new.

    ``belief``: the posterior's confidence, interval and hint; ``best``: the estimates'
    optimum, when it changed; ``strategy``: the strategy to run, when it changed or
    was asked for again, and is not held back; ``reactions``: discovery's turn per
    state, likewise.
    """

    belief: Optional[Belief] = None
    best: Optional[Tuple[int, ...]] = None
    strategy: Optional[Tuple[int, ...]] = None
    reactions: Optional[Tuple[float, ...]] = None


def own_kind(p: Presentation, s: LearnerSettings) -> Presentation:
    """
    Return ``p`` as a presentation of the learner's payoff kind; InputError if another.

    One message of another kind never decides what a learner learns: the kind is the
    learner's setting. A presentation that does not say (a file's line, a priming
    bag) is taken as that kind, and so checked (a negative path is refused).
    """
    if p.kind is None:
        return dataclasses.replace(p, kind=s.payoff_kind,
                                   nonnegative=PAYOFF_KINDS[s.payoff_kind].nonnegative).check(
            len(s.states), len(s.decisions))
    if p.kind != s.payoff_kind:
        raise InputError('payoff_kind', p.kind, f'this learner learns {s.payoff_kind} '
                         'payoffs (its payoff parameter); another kind needs a learner of '
                         'its own')
    return p


@dataclass
class LearnerChoices:
    """
    What a learner publishes and how much it explores: writable, read at each choice.

    Named as the learner node's writable parameters: ``confidence_threshold`` for
    ``publish_when: confident``, ``tolerance`` of the belief's within-tolerance
    confidence, ``max_trial_share`` for reaction discovery.
    """

    require_identifiable: bool = True
    publish_when: str = 'identifiable'
    confidence_threshold: float = 0.95
    tolerance: float = TOLERANCE
    exploration: str = DEFAULT_EXPLORATION
    epsilon: float = 0.1
    thompson_scale: float = THOMPSON_SCALE
    max_trial_share: float = DEFAULT_TRIAL_SHARE


class OnlineLearner:
    """
    Learn presentations as they come; say what to run and how sure it is (module docstring).

    Its writable settings are ``choices`` (:class:`LearnerChoices`), read at each
    choice; ``trial_share`` sets discovery's share of trials at once.
    """

    def __init__(self, settings: LearnerSettings, log: Log) -> None:
        self.settings = settings
        self.log = log
        self.choices = LearnerChoices()
        #: What it learned, on disk: its snapshot, journal and lock.
        self.store = LearnerStore(settings.checkpoint, log)
        self.reset()

    def reset(self) -> None:
        """Forget everything learned: a new session, and discovery afresh."""
        s = self.settings
        self.session = LearningSession(
            len(s.states), len(s.decisions), s.step_payoffs, regressor=s.regressor,
            forgetting=s.forgetting, prior=s.prior, gate=s.gate, keep_history=False)
        self.discovery = Discovery.over(s.states, s.space, self.choices.max_trial_share) \
            if s.space is not None else None
        self.trial: Optional[Tuple[int, int]] = None  # (state, candidate) last asked for
        #: discovery's candidate per state last asked for: a presentation run wholly with
        #: it is that strategy's record
        self.candidates_running: Optional[Tuple[int, ...]] = None
        self.solution: Optional[Solution] = None
        self.belief: Optional[Belief] = None
        self.since_snapshot = 0
        self.recent: 'OrderedDict[str, None]' = OrderedDict()  # sources, latest last
        # what was published last: what the node says it runs, and what is new
        self.published_best: Optional[Tuple[int, ...]] = None
        self.running: Optional[Tuple[int, ...]] = None
        self.reactions_running: Optional[Tuple[float, ...]] = None

    @property
    def est(self) -> OnlineEstimator:
        """Return the estimator of this learner's session."""
        return self.session.est

    @property
    def trial_share(self) -> float:
        """Return the share of bumps discovery may spend on trials (``max_trial_share``)."""
        return self.choices.max_trial_share

    @trial_share.setter
    def trial_share(self, value: float) -> None:
        """Apply ``max_trial_share`` from the next choice on."""
        self.choices.max_trial_share = value
        if self.discovery is not None:
            self.discovery.max_trial_share = value

    # -- learning ------------------------------------------------------------------------
    def take(self, obj: Dict[str, Any], line: Optional[str] = None,
             journal: bool = True) -> Outcome:
        """
        Learn one decoded presentation object, unless it is a repeat; say what became of it.

        ``journal``: append it to the journal (``line`` as received, else ``obj`` as
        JSON) before learning it, and snapshot every ``snapshot_every``; replaying the
        journal does neither, and logs nothing. InputError if it is malformed.
        """
        s = self.settings
        p = own_kind(presentation_from_obj(obj, s.states, s.decisions), s)
        source, index = presentation_id(obj)  # on the topic a presentation is named
        self.recent[source] = None
        self.recent.move_to_end(source)
        while len(self.recent) > ACK_SOURCES:
            self.recent.popitem(last=False)

        def write() -> None:
            if journal:
                self.store.append(line if line is not None else
                                  json.dumps(obj, separators=(',', ':')))

        out = self.session.offer(p, write)
        if journal:
            self._say(out, source, index, p.payoff)
        if out.kind in ('repeat', 'refused'):
            return out
        # discovery learns what the estimator learned: nothing the gate held back
        if self.discovery is not None and p.turns is not None and \
                p.step_payoffs is not None and out.kind in ('learned', 'change'):
            outside = self.discovery.learn(p.states, p.turns, p.step_payoffs, self.trial,
                                           strategy=self.candidates_running)
            if outside and journal:
                self.log.warn(loggable(f'presentation {source} {index}: {outside} turns '
                                       'outside the reaction space, not learned by '
                                       'discovery'))
        self.since_snapshot += 1
        if journal and self.since_snapshot >= s.snapshot_every:
            self.save()
        return out

    def _say(self, out: Outcome, source: str, index: int, payoff: float) -> None:
        """Log what became of a presentation received."""
        log = self.log
        if out.kind == 'repeat':
            log.info(loggable(f'repeat dropped: {source} index {index}'))
        if out.skipped:
            log.warn(loggable(f'gap: {source} skipped {out.skipped} presentations '
                              f'before index {index}'))
        if out.kind == 'refused':
            log.warn(loggable(f'presentation {source} {index} refused: {out.why}'))
        elif out.kind == 'held':
            log.warn(loggable(f'presentation {source} {index} held back: payoff '
                              f'{payoff:.6g} is {out.z:.1f} standard deviations from the '
                              'prediction'))
        elif out.kind == 'change':
            log.warn(f'the world changed: {self.est.change_window} implausible '
                     'presentations in a row; posterior widened')

    # -- choices -------------------------------------------------------------------------
    def solve(self) -> Optional[Solution]:
        """Solve the direct problem on the estimates (None, and a warning, if it cannot)."""
        try:
            self.solution = self.est.solve(self.settings.method)
        except (MultichainError, InputError) as e:
            self.log.warn(f'direct problem not solved: {e}')
            self.solution = None
        return self.solution

    def best(self) -> Optional[Tuple[int, ...]]:
        """Return the estimates' optimum last solved (0-based), or None."""
        sol = self.solution
        return None if sol is None else tuple(int(k) for k in sol.strategy)

    def update_belief(self) -> Optional[Belief]:
        """Sample the posterior: confidence, interval and hint (None if it cannot)."""
        s = self.settings
        try:
            self.belief = belief(self.est, belief_rng(s.seed, self.est), s.samples, s.method,
                                 self.choices.tolerance)
        except (LinAlgError, ValueError) as e:
            self.log.warn(f'posterior not computed: {e}')
            self.belief = None
        return self.belief

    def to_run(self, best: Tuple[int, ...]) -> Tuple[int, ...]:
        """Return the strategy the executor runs now, by ``exploration``."""
        if self.choices.exploration == 'none':
            return best
        rng = np.random.default_rng([self.settings.seed, self.est.presentations, 1])
        try:
            return tuple(explore(self.est, self.choices.exploration, rng, self.choices.epsilon,
                                 self.settings.method, best, self.choices.thompson_scale))
        except (LinAlgError, ValueError) as e:
            self.log.warn(f'exploration failed, running the optimum: {e}')
            return best

    def held_back(self) -> Optional[str]:
        """
        Return why the strategy may not be published yet, or None if it may.

        As :func:`bumper_mdp.mdp.exploration.held_back` says, with the choices:
        ``publish_when: confident`` asks the belief to reach ``confidence_threshold``,
        whatever the exploration.
        """
        c = self.choices
        confident = None if c.publish_when != 'confident' else (
            self.belief is not None and self.belief.confidence >= c.confidence_threshold)
        return held_back(self.est, c.exploration, c.require_identifiable, confident)

    def update(self, force: bool = False) -> Publication:
        """
        Solve, sample the posterior, and say what is new to publish.

        ``force``: the strategy (or the reactions) even if it was published already.
        """
        self.solve()
        out = Publication(belief=self.update_belief())
        best = self.best()
        if best is not None and best != self.published_best:
            self.published_best = out.best = best
        if self.discovery is not None:
            out.reactions = self.reactions_to_publish(force)
        elif best is not None:
            out.strategy = self.strategy_to_publish(self.to_run(best), force)
        return out

    def strategy_to_publish(self, strategy: Tuple[int, ...],
                            force: bool = False) -> Optional[Tuple[int, ...]]:
        """Return ``strategy`` if it is to be published now, and note it as running."""
        if self.held_back() is not None or (strategy == self.running and not force):
            return None
        old, self.running = self.running, strategy
        s = self.settings
        self.log.info(
            f'strategy {describe_strategy(strategy, s.states, s.decisions)} after '
            f'{self.est.presentations} presentations'
            + ('' if old is None or old == strategy else
               f' (was {describe_strategy(old, s.states, s.decisions)})'))
        return strategy

    def reactions_to_publish(self, force: bool = False) -> Optional[Tuple[float, ...]]:
        """Return discovery's reaction strategy if it is to be published now (noted)."""
        angles = self.choose_reactions()
        if angles is None or (angles == self.reactions_running and not force):
            return None
        self.reactions_running = angles
        trial, states = self.trial, self.settings.states
        self.log.info(f'reaction strategy ({describe_reactions(angles, states)}) after '
                      f'{self.est.presentations} presentations'
                      + (f', a trial in {states[trial[0]]}' if trial else ''))
        return angles

    def runnable(self) -> Tuple[Optional[Tuple[int, ...]], Optional[str]]:
        """Solve; return the strategy to run now, or None and why it cannot be."""
        best = self.best() if self.solve() is not None else None
        why = self.held_back()
        if why is not None:
            return None, why
        if best is None:
            return None, 'direct problem not solved (see the log)'
        return self.to_run(best), None

    def status(self) -> Tuple[bool, str]:
        """Return whether the strategy is identifiable, and that in words."""
        if self.est.identifiable():
            return True, 'strategy identifiable'
        return False, f'{len(self.est.unvisited())} (state, decision) pairs not seen yet'

    def choose_reactions(self) -> Optional[Tuple[float, ...]]:
        """Return the turn per state to run, the incumbent or one trial (None: none yet)."""
        d = self.discovery
        if d is None:
            return None
        rng = np.random.default_rng([self.settings.seed, self.est.presentations, 2])
        expected = d.bumps / max(self.est.presentations, 1)
        try:
            f, self.trial = d.choose(rng, expected)
        except (LinAlgError, ValueError) as e:
            self.log.warn(f'reaction discovery failed, running the incumbent: {e}')
            f, self.trial = d.incumbent(), None
        self.candidates_running = f
        return None if f is None else tuple(d.angles(f))

    def acknowledgements(self) -> Dict[str, Dict[str, Any]]:
        """
        Per source, what was taken: the backlog a recorder measures.

        The ``ACK_SOURCES`` sources taken from most recently: a recorder that sends
        looks for its own, and 5,000 sources made every publication 204 kB.
        """
        missing = self.session.missing_per_source()
        seen = self.session.seen
        recent = [k for k in self.recent if k in seen] or list(seen)[-ACK_SOURCES:]
        return {source: {'taken': seen[source].count, 'last': seen[source].last,
                         'missing': missing[source]} for source in recent}

    def diagnostics(self, rejected: int) -> Dict[str, Any]:
        """
        Return what it learned, refused and believes, for people: ``/diagnostics`` values.

        ``rejected``: messages refused before they were presentations.
        """
        s, est, sol, b = self.settings, self.est, self.solution, self.belief
        running, reactions = self.running, self.reactions_running
        unvisited = [f'{s.states[i]}/{s.decisions[k]}' for i, k in est.unvisited()]
        values: Dict[str, Any] = {
            'presentations': est.presentations, 'identifiable': est.identifiable(),
            'unvisited': ', '.join(unvisited) or 'none',
            'covariance_trace': f'{est.covariance_trace:.6g}',
            'noise_sd': f'{est.s2 ** 0.5:.6g}', 'regressor': est.regressor,
            'forgetting': est.forgetting, 'rejected': rejected,
            'held_back_now': len(est.held), 'outliers': est.outliers,
            'changes': est.changes, 'sources': len(self.session.seen),
            'missing': self.session.missing, 'step_payoffs': s.step_payoffs,
            'learned_steps': est.step_observations, 'learned_totals': est.total_observations,
            'step_correlation': f'{est.step_correlation:.3g}', **self.session.counts}
        journal = self.store.journal
        if journal is not None:
            values['not_on_disk'] = len(journal.pending)
            values['disk'] = journal.refused or self.store.save_error or 'ok'
        if b is not None:
            values['confidence'] = f'{b.confidence:.4g}'
            values['near_confidence'] = f'{b.near_confidence:.4g}'
            values['ties'] = '; '.join(describe_strategy(f, s.states, s.decisions)
                                       for f in b.ties) or 'none'
            values['mean_payoff_interval'] = f'{b.interval[0]:.6g} .. {b.interval[1]:.6g}'
            values['next_demonstration'] = describe_strategy(
                b.next_demonstration, s.states, s.decisions)
        values['tolerance'] = self.choices.tolerance
        values['exploration'] = self.choices.exploration
        if running is not None:
            values['running'] = describe_strategy(running, s.states, s.decisions)
        if sol is not None:
            values['strategy'] = describe_strategy(sol.strategy, s.states, s.decisions)
            values['mean_payoff_estimate'] = f'{sol.mean_payoff:.6g}'
        if self.discovery is not None:
            values.update(self.discovery_values(reactions))
        return values

    def discovery_values(self, reactions: Optional[Tuple[float, ...]]) -> Dict[str, Any]:
        """Return what reaction discovery believes and tries, for people."""
        d, trial, states = self.discovery, self.trial, self.settings.states
        assert d is not None
        out: Dict[str, Any] = {'reaction_steps': d.bumps, 'reaction_trial_steps': d.trial_bumps,
                               'reaction_turns_outside': d.outside}
        if reactions is not None:
            out['reactions_running'] = describe_reactions(reactions, states)
            out['reaction_trial'] = 'none' if trial is None else \
                f'{states[trial[0]]} -> {reaction_name(d.space.angles[trial[1]])}'
        inc = d.incumbent() if d.bumps else None
        if inc is not None:
            out['reactions_best'] = describe_reactions(d.angles(inc), states)
            out['reactions_best_mean_payoff'] = f'{d.value(inc):.4g}'
        for i, tried in enumerate(d.summary() if d.bumps else []):
            tried.sort(key=lambda t: -t[2])
            out[f'reactions_tried[{states[i]}]'] = '; '.join(
                f'{reaction_name(a)} {n} steps {mean:.3g}+-{sd:.2g}'
                + (' retired' if retired else '') for a, n, mean, sd, retired in tried)
        return out

    # -- persistence ---------------------------------------------------------------------
    def recover(self, prime: List[str]) -> None:
        """
        Load the snapshot and replay the journal after it; else learn ``prime`` files.

        With a checkpoint the checkpoint is locked first, and released again if this
        fails (a refused snapshot leaves it free for another learner).
        """
        try:
            self._recover(prime)
        except BaseException:
            self.release()
            raise

    def _recover(self, prime: List[str]) -> None:
        store = self.store
        if not store.checkpoint:
            self.prime(prime)
            return
        store.take_lock()  # before anything is read
        data = store.snapshot()
        offset = self.load(data) if data is not None else 0
        replayed = 0
        for line in store.replay(offset):
            try:
                self.take(load_obj(line), journal=False)
                replayed += 1
            except InputError as e:
                self.log.warn(f'journal line refused again: {e}')
        store.open_journal()
        if offset or replayed:
            self.log.info(f'resumed from {store.checkpoint} and {replayed} journal lines '
                          f'after it: {self.est.presentations} presentations')
        else:
            self.prime(prime)
        if replayed:
            self.save()

    def load(self, data: Dict[str, Any]) -> int:
        """Take a snapshot's state; returns the journal offset it covers."""
        s = self.settings
        try:
            if data.get('states') != list(s.states) or \
                    data.get('decisions') != list(s.decisions):
                raise InputError('checkpoint', s.checkpoint, 'was written for other '
                                 f'states or decisions ({shown(data.get("states"))}, '
                                 f'{shown(data.get("decisions"))})')
            saved = data.get('world') or ''
            if saved and s.world and saved != s.world:
                raise InputError('checkpoint', s.checkpoint, f"learned world '{saved}', "
                                 f"not this learner's '{s.world}': give it a checkpoint "
                                 'of its own (the default has {world} in it)')
            offset = int(data['journal_offset'])
        except InputError:
            raise  # it names its field already
        except (KeyError, TypeError, ValueError, AttributeError, OverflowError) as e:
            raise InputError('checkpoint', s.checkpoint, f'malformed: {e}') from None
        if offset < 0:
            raise InputError('checkpoint: journal_offset', offset, 'must be >= 0')
        session = LearningSession.from_dict(data, len(s.states), len(s.decisions),
                                            s.step_payoffs)
        taken = sum(seen.count for seen in session.seen.values())
        if taken > offset // MIN_JOURNAL_LINE:
            # every presentation named was journalled before the snapshot: no more
            # can have been seen than its journal has lines
            raise InputError('checkpoint: seen', f'{taken} indices', f'more than the '
                             f'{offset} bytes of journal it covers can hold')
        if session.est.payoff_kind not in (None, s.payoff_kind):
            raise InputError('checkpoint', s.checkpoint, f'learned '
                             f'{shown(session.est.payoff_kind)} payoffs, not this learner\'s '
                             f'{s.payoff_kind} (its payoff parameter)')
        if self.discovery is not None and data.get('discovery') is not None:
            self.discovery.load(data['discovery'])
        self.session = session
        return offset

    def save(self) -> Optional[str]:
        """
        Write a snapshot covering the journal so far; return why not, if not.

        A disk that refuses it leaves the old snapshot in place (:class:`LearnerStore`),
        and learning goes on.
        """
        s = self.settings
        why = self.store.save(lambda offset: {
            'format': SNAPSHOT_FORMAT, 'states': list(s.states),
            'decisions': list(s.decisions), 'world': s.world, 'journal_offset': offset,
            **self.session.to_dict(),
            **({'discovery': self.discovery.to_dict()} if self.discovery else {})})
        if why is None:
            self.since_snapshot = 0
        return why

    def prime(self, files: List[str]) -> None:
        """Learn from presentation files (journalled like any other)."""
        from bumper_mdp.io.bag import read_presentations  # rosbags: only when priming
        s = self.settings
        for path in files:
            ps, errors = read_presentations(path, s.states, s.decisions)
            for e in errors:
                self.log.warn(f'prime: skipped {e}')
            for n, p in enumerate(ps):
                obj = presentation_to_obj(p, s.states, s.decisions)
                obj.update(session=f'prime:{path}', index=n)
                self.take(obj)
            self.log.info(f'primed from {path}: {len(ps)} presentations')
        if files:
            self.save()

    def forget(self) -> Tuple[bool, str]:
        """
        Reset, keeping the old journal beside the new one; ``(done, what happened)``.

        The old journal gets a name of its own (``<journal>.<time>.reset``, then
        ``.2.reset``, ... within one second): a reset never overwrites another. If
        the disk refuses, nothing is forgotten.
        """
        message = 'estimator reset'
        if self.store.journal is not None:
            try:
                old = self.store.set_aside()
            except OSError as e:
                return False, (f'not reset: cannot set the journal aside '
                               f'({e.strerror or e}); nothing was forgotten')
            message = f'estimator reset; old journal kept as {old}'
        self.reset()
        why = self.save()
        return True, message + (f' ({why})' if why else '')

    def close(self) -> None:
        """Write a last snapshot, so the next start replays nothing; free the checkpoint."""
        self.store.close(self.save)

    def release(self) -> None:
        """Free the checkpoint's lock, if held."""
        self.store.release()
