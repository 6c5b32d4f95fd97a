"""
``bumper-mdp demo``: the closed loop, every node in its own process over DDS.

Phase 1: ``scripted_operator`` teaches for ``--teach`` presentations (at most; it
ends once the learner is ``--confidence`` sure) while the ``learner`` publishes its
estimates, confidence and strategy. Phase 2: the
operator hands over and ``policy_executor``, which has been running all along and
took the learned strategy by hot swap, drives for ``--run`` presentations. The
``teleop_recorder`` measures both phases the same way, so the summary compares the
operator's mean payoff per bump with the learned policy's. Both drive through
``cmd_vel_mux`` (the operator's priority wins), so handing over is the operator
letting go, and every presentation says who decided (``decided_by``).

With ``--sensor scan`` (room world) the bumps come from ``scan_bumper`` on
base_sim's simulated lidar, as on a robot without bumpers. ``--exploration`` is
what the learner has the executor run (its default, ``thompson``, keeps exploring
while the executor drives; ``none`` is the paper's rule); with
``--drift FILE --drift-at Q`` base_sim's world changes to FILE (a model file in the
markov world, a room file in the room world) after Q presentations, counted from
the start, so you can watch the executor follow it (or, with ``none``, not). With
``--discover`` (room world) the learner discovers reactions: the operator shows
+-90 degrees, and in phase 2 the executor runs the turns the learner proposes, trials
included (``DISCOVER_RUN`` presentations unless ``--run`` says otherwise).
"""

from dataclasses import dataclass, replace
import json
import os
from pathlib import Path
import threading
import time
from typing import Dict, Optional

import numpy as np

from bumper_mdp.app.demo_args import demo_options, DemoOptions
from bumper_mdp.app.processes import child_env, NodeProcess
from bumper_mdp.app.run_spec import file_parameters, LOCKSTEP_TIME_STEP, render, RunSpec
from bumper_mdp.app.report import names_model, per_bump
from bumper_mdp.io.errors import InputError
from bumper_mdp.io.journal import journal_path
from bumper_mdp.io.resources import config_path
from bumper_mdp.mdp.context import DEFAULT_CONTEXT
from bumper_mdp.mdp.direct import brute_force
from bumper_mdp.mdp.model import describe_strategy, format_strategy, load_model
from bumper_mdp.robot.reactions import turn_errors_deg
from bumper_mdp.sim.worlds import WORLDS

#: Set by ``bumper-mdp demo``'s SIGTERM handler: the demo's loops stop as on Ctrl-C.
TERMINATED = threading.Event()


@dataclass(frozen=True)
class PhaseDefaults:
    """
    What a world's demo runs unless its options say otherwise.

    At most ``teach`` presentations in phase 1 (it ends earlier once the learner is
    confident), ``run`` in phase 2, of ``bumps`` bumps each, at ``rtf``; in ``room``
    (config-relative; None: the world's own file).
    """

    teach: int
    run: int
    bumps: int
    rtf: float
    room: Optional[str]


#: A world with walls (a room): the L room, whose best strategy stands out from the next
#: ones, so a user sees the difference (in the empty square the good ones are close,
#: docs/benchmarks.md). A chain: the paper's 30-bump presentations. A free-running
#: world (physics, on its own clock as a robot) runs at real time.
ROOM_DEMO = PhaseDefaults(teach=20, run=10, bumps=8, rtf=60.0, room='rooms/l_shaped.yaml')
CHAIN_DEMO = PhaseDefaults(teach=12, run=4, bumps=30, rtf=60.0, room=None)


def demo_defaults(world: str) -> PhaseDefaults:
    """Return the demo's defaults for a world kind, by what the kind is."""
    kind = WORLDS[world]
    base = ROOM_DEMO if kind.scans else CHAIN_DEMO
    return replace(base, rtf=1.0) if kind.free_running else base


#: Wall seconds a phase may take unless ``--timeout`` says; a free-running world runs
#: at real time by default, so its phases take as long as a robot's.
PHASE_TIMEOUT, FREE_RUNNING_TIMEOUT = 300.0, 3600.0


#: Phase 2's presentations with ``--discover``: trials take time to pay off.
DISCOVER_RUN = 30

#: Seconds phase 2 waits at most, before its first line, for every executor to say it
#: runs the learner's strategy (on a busy machine that can come well after it).
HANDOVER_TIMEOUT = 10.0

#: How far ahead the demo's drivers promise a cruise command (s; see ``command_horizon``).
DRIVER_HORIZON = 1.0


def turn_error_summary(results):
    """
    Return ``{median, p95, max, n}`` of |measured - commanded| turn (degrees).

    Over the ``ReactionResult`` of every reaction that was meant to finish its turn
    (``turn_errors_deg``); None when there were none.
    """
    errors = turn_errors_deg(results)
    if not errors:
        return None
    return {'median': float(np.median(errors)), 'p95': float(np.percentile(errors, 95)),
            'max': float(max(errors)), 'n': len(errors)}


def given(value, default):
    """Return an option's value, or the default when the option was not on the line."""
    return default if value is None else value


#: The demo's numeric options: (name, attribute, lowest, highest, lowest allowed).
LIMITS = (('--teach', 'teach', 1, 10_000, True), ('--run', 'run', 1, 10_000, True),
          ('--bumps', 'bumps', 1, 100_000, True), ('--rtf', 'rtf', 0.0, 1000.0, False),
          ('--confidence', 'confidence', 0.0, 1.0, False),
          ('--epsilon', 'epsilon', 0.0, 1.0, True), ('--robots', 'robots', 1, 64, True),
          ('--seed', 'seed', 0, 2**31 - 1, True), ('--drift-at', 'drift_at', 1, 10_000, True),
          ('--timeout', 'timeout', 0.0, 1e6, False),
          ('--lockstep-timeout', 'lockstep_timeout', 0.0, 60.0, False),
          ('--max-trial-share', 'max_trial_share', 0.0, 1.0, True))


def check_args(args):
    """
    Refuse an option out of its range, naming it: InputError (exit 2).

    A value of 0 for a count was once taken as "not given" (``--bumps 0`` ran 8),
    and ``--confidence 2`` was accepted.
    """
    import math
    for option, attr, lo, hi, closed in LIMITS:
        value = getattr(args, attr, None)
        if value is None:
            continue
        if isinstance(value, float) and not math.isfinite(value):
            raise InputError(option, value, 'must be a finite number')
        if not (lo <= value if closed else lo < value) or value > hi:
            raise InputError(option, value, f'must be in {"[" if closed else "("}{lo:g}, '
                             f'{hi:g}]')


class DemoError(RuntimeError):
    """The demo could not finish: a node died or a phase timed out."""


class Demo:
    """Start the nodes, switch phases, collect the figures, stop the nodes."""

    def __init__(self, args: DemoOptions):
        self.args = args
        self.world = args.world
        d = demo_defaults(self.world)
        self.teach = given(args.teach, d.teach)
        self.discover = args.discover
        kind = WORLDS[self.world]
        check_args(args)
        if self.discover and not kind.scans:
            raise InputError('--discover', self.world, 'needs the room world (the markov '
                             'world has no turns to discover)')
        self.run_n = given(args.run, DISCOVER_RUN if self.discover else d.run)
        self.bumps = given(args.bumps, d.bumps)
        self.rtf = given(args.rtf, d.rtf)
        # lock-stepped, what the nodes command is what the world does at any speed-up;
        # the physics world never waits for a command, as a robot does not
        self.lockstep = args.lockstep and not kind.free_running
        self.reaction_control = args.reaction_control
        self.phase_timeout = args.timeout or (FREE_RUNNING_TIMEOUT if kind.free_running
                                              else PHASE_TIMEOUT)
        self.lockstep_timeout = args.lockstep_timeout  # None: base_sim's
        # the drivers' promises let a lock-stepped base_sim take a whole segment at once
        self.horizon = DRIVER_HORIZON if args.horizon and self.lockstep else 0.0
        self.out = Path(args.out)
        self.out.mkdir(parents=True, exist_ok=True)
        self.model_path = args.model or str(config_path('paper_table1.yaml'))
        self.room_path = args.room or (str(config_path(d.room)) if d.room else '')
        self.threshold = args.confidence
        self.model = load_model(self.model_path)
        if args.context != DEFAULT_CONTEXT:
            if not kind.scans:
                raise InputError('--context', self.world, 'needs a world with walls (the '
                                 'markov world has no legs to observe)')
            self.model = names_model(self.model, args.context)
        self.exploration = args.exploration
        self.drift = args.drift
        self.drift_at = args.drift_at or 0
        if self.drift and not self.drift_at:
            raise InputError('--drift-at', None, 'is needed with --drift: Q presentations '
                             'from the start')
        self.sensor = args.sensor
        if self.sensor == 'scan' and not kind.scans:
            raise InputError('--sensor', 'scan', 'needs the room world (the markov world '
                             'has no geometry to scan)')
        self.robots = args.robots
        #: The run, as the launch file describes one: one learner for a fleet.
        self.spec = RunSpec(
            robots=self.robots, sensor=self.sensor, world=self.world,
            room_file=self.room_path, model_file=self.model_path,
            drift_file=self.drift or '', drift_at=self.drift_at, use_sim_time=True,
            real_time_factor=self.rtf, lockstep=self.lockstep,
            lockstep_timeout=self.lockstep_timeout, time_step=LOCKSTEP_TIME_STEP,
            paused=True,
            seed=args.seed, bumps=self.bumps, session_dir=str(self.out),
            session_name='demo', discover=self.discover,
            context=None if args.context == DEFAULT_CONTEXT else args.context,
            checkpoint=str(self.out / 'learner_checkpoint.json'),
            exploration=self.exploration, step_payoffs=args.step_payoffs,
            max_trial_share=args.max_trial_share,
            # it publishes after every presentation, so each line below shows the
            # confidence that presentation gave
            publish_period=0.0, executor_enabled=False,
            reaction_control=self.reaction_control, command_horizon=self.horizon,
            strategies=args.strategies or '', epsilon=args.epsilon)
        self.runs = render(self.spec, file_parameters(str(config_path('bumper_mdp.yaml'))))
        # one robot: the plain names; a fleet: /robot1, /robot2, ... and one learner
        self.namespaces = list(dict.fromkeys(s.namespace for s in self.graph
                                             if s.robot is not None))
        self.sessions = [run.parameters['session_name'] for run in self.runs
                         if run.executable == 'teleop_recorder']
        self.procs: Dict[str, NodeProcess] = {}

    @property
    def graph(self):
        """Return the nodes of the run (``run_spec.NodeSpec``), as the launch file starts them."""
        return [run.node for run in self.runs]

    def parameters(self, key):
        """Return what the demo gives the node ``key`` (``robot1/base_sim``, ``learner``)."""
        return next(run.parameters for run in self.runs if run.node.key == key)

    def start(self):
        """Start the nodes on a clean folder: nothing of an earlier run is resumed."""
        import shutil
        checkpoint = Path(self.spec.checkpoint)
        for f in (checkpoint, Path(journal_path(str(checkpoint))),
                  self.out / 'summary.json', self.out / 'report.png'):
            f.unlink(missing_ok=True)
        for old in self.out.glob('demo*'):  # JSONL, the bags and any later parts
            if old.is_dir():
                shutil.rmtree(old)
            elif old.suffix == '.jsonl':
                old.unlink()
        params = self.write_params()
        for spec in self.graph:
            remaps = dict(spec.remaps, **({'__ns': spec.namespace} if spec.namespace else {}))
            self.procs[spec.key] = NodeProcess(spec.executable, self.out / 'logs',
                                               params_file=params, remaps=remaps or None)

    def write_params(self):
        """
        Write ``params.yaml``: config/bumper_mdp.yaml, then each node's rendered values.

        Each node's values go into a section of its full name after the file's own
        sections: rcl takes a later section's value, and a node section of a parameter
        file would win over ``-p`` overrides (which rcl files under ``/**``).
        """
        import yaml
        with open(config_path('bumper_mdp.yaml'), encoding='utf-8') as f:
            data = yaml.safe_load(f)
        for run in self.runs:
            data[run.node.full_name] = {'ros__parameters': dict(run.parameters)}
        path = self.out / 'params.yaml'
        with open(path, 'w', encoding='utf-8') as f:
            yaml.safe_dump(data, f, sort_keys=False)
        return path

    def stop(self):
        for proc in self.procs.values():
            proc.close()

    def check_alive(self):
        """Raise DemoError if a node died, KeyboardInterrupt once SIGTERM was noted."""
        if TERMINATED.is_set():
            raise KeyboardInterrupt
        for name, proc in self.procs.items():
            if not proc.alive():
                tail = proc.output().strip().splitlines()[-3:]
                raise DemoError(f'{name} exited with {proc.proc.returncode}: '
                                + ' | '.join(tail))

    def main(self):
        """Run both phases; returns the summary dict."""
        import rclpy
        from bumper_mdp.nodes.demo_monitor import Monitor
        os.environ.update(child_env(self.out))
        mon = None
        try:
            self.start()
            rclpy.init()
            mon = Monitor(self.model, self.namespaces)
            self.wait_connected(mon)
            self.wait_graph(mon)
            for ns in self.namespaces:  # every node is up and connected: time starts
                mon.set_flag(f'{ns}/base_sim'.lstrip('/'), 'paused', False)
            wall0 = time.monotonic()
            shown, last = self.phase(mon, 1, self.taught_enough(mon), self.teach)
            switch = mon.mark_switch(self.sessions)
            # what the operator taught: also one that ended while phase 1 was ending
            taught = [p for p in mon.presentations if p['t_end'] <= mon.switch_of(p)]
            last = self.finish_lines(mon, taught, shown, self.teach, last)
            self.confidence = last[0] if last else mon.confidence
            self.ended = ('confident' if self.confidence >= self.threshold else
                          'maximum' if len(taught) >= self.teach else 'no longer confident')
            print(f'phase 1 ended after {len(taught)} presentations: ' + {
                'confident': f'the learner is confident ({self.confidence:.3f} >= '
                             f'{self.threshold})',
                'maximum': f'the maximum of {self.teach} (confidence {self.confidence:.3f})',
                'no longer confident': f'the learner was confident, then {self.confidence:.3f}'
                                       ' after one that ended during the switch'}[self.ended],
                  flush=True)
            print(f'phase 2: policy_executor drives with {self.handover(mon)} '
                  f'(hot-swapped while running)', flush=True)
            self.switch = switch
            total = self.run_n * self.robots
            shown, last = self.phase(mon, 2, lambda last: len(mon.policy_presentations()) >=
                                     total, total)
            self.finish_lines(mon, list(mon.policy_presentations()), shown, total, last)
            wall = time.monotonic() - wall0
            self.settle(mon)
            return self.summary(mon, wall)
        finally:
            if mon is not None:
                mon.destroy_node()
            rclpy.try_shutdown()
            self.stop()

    def taught_enough(self, mon):
        """
        Return phase 1's end: given the last line's ``(confidence, strategy)``, is it over.

        It is over at the maximum, or once the learner is confident after the last
        presentation shown and has proposed a strategy (with ``--discover``: reactions)
        to run.
        The confidence is the one the learner said after that presentation, not the
        latest on ``confidence``: that topic can overtake ``presentations`` and show a
        belief from a presentation this monitor has not heard of yet.
        """
        def done(last):
            return len(mon.presentations) >= self.teach or (
                last is not None and last[0] >= self.threshold and
                self.proposed(mon) is not None)
        return done

    def proposed(self, mon):
        """Return what the learner has the executor run: its reactions discovering."""
        return mon.reaction_strategy if self.discover else mon.strategy

    def all_running(self, mon):
        """Whether every executor runs what the learner proposed last (or it proposed none)."""
        wanted = self.proposed(mon)
        running = mon.reactions if self.discover else mon.actives
        return wanted is None or all(running.get(ns) == tuple(wanted)
                                     for ns in self.namespaces)

    def handover(self, mon):
        """
        Have every executor drive instead of its operator; return what the first runs.

        The executor says what it runs on ``active_strategy``, which can come after the
        learner's ``strategy`` that ended phase 1: shown at once, phase 2 would open
        with the strategy it ran before, or none.
        """
        for ns in self.namespaces:
            mon.set_enabled(f'{ns}/scripted_operator'.lstrip('/'), False)
            mon.set_enabled(f'{ns}/policy_executor'.lstrip('/'), True)
        self.settle(mon, timeout=HANDOVER_TIMEOUT)
        return self.running(mon)

    def running(self, mon):
        """Return the executor's strategy in words; with ``--discover`` its turns."""
        from bumper_mdp.robot.reactions import describe_reactions
        turns = mon.reactions.get(self.namespaces[0])
        if self.discover and turns:
            return f'({describe_reactions(turns, self.model.states)})'
        return mon.show(mon.active)

    def settle(self, mon, timeout=2.0):
        """
        Wait (``timeout`` s at most) until every executor runs the learner's last proposal.

        One in the middle of a manoeuvre takes a new strategy when the manoeuvre ends,
        so the summary would catch the robots of a fleet running different ones.
        """
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and not self.all_running(mon):
            mon.spin_once()
            self.check_alive()

    def wait_connected(self, mon, timeout=30.0):
        """
        Wait until the recorder's presentations reach the learner and this monitor.

        A short demo (three 10-bump presentations are a second of wall time at 60x)
        could otherwise end before discovery had joined them: the learner learned
        nothing, or the monitor heard the learner before any presentation.
        """
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            subs = {i.node_name for i in mon.get_subscriptions_info_by_topic(
                mon.resolve_topic_name('presentations'))}
            pubs = {i.node_name for i in mon.get_publishers_info_by_topic(
                mon.resolve_topic_name('presentations'))}
            if {'learner', 'demo_monitor'} <= subs and 'teleop_recorder' in pubs:
                return
            mon.spin_once()
            self.check_alive()
        raise DemoError(f'the nodes did not connect within {timeout:.0f} s')

    def wait_graph(self, mon, timeout=30.0, still=0.5):
        """
        Wait until every node of the run is up and the graph stood still ``still`` s.

        base_sim starts paused: simulated time starts only once every node is there
        and the topics between them no longer change (the links have been made), so a
        seeded run starts the same way whatever start-up took.
        """
        wanted = {spec.full_name for spec in self.graph}
        deadline = time.monotonic() + timeout
        last, since = None, time.monotonic()
        while time.monotonic() < deadline:
            mon.spin_once()
            self.check_alive()
            have = {f"{ns.rstrip('/')}/{name}" for name, ns in
                    mon.get_node_names_and_namespaces()}
            graph = tuple(sorted(
                (topic, tuple(sorted((i.node_namespace, i.node_name) for i in
                                     mon.get_publishers_info_by_topic(topic))),
                 tuple(sorted((i.node_namespace, i.node_name) for i in
                              mon.get_subscriptions_info_by_topic(topic))))
                for topic, _ in mon.get_topic_names_and_types()))
            if graph != last or not wanted <= have:
                last, since = graph, time.monotonic()
            elif time.monotonic() - since >= still:
                return
        raise DemoError(f'the nodes did not all come up within {timeout:.0f} s: missing '
                        + ', '.join(sorted(wanted - have)))

    def phase(self, mon, n, done, total):
        print(f'phase {n}: ' + (f'scripted_operator teaches until the learner is confident '
                                f'(>= {self.threshold}), at most' if n == 1 else
                                'learned policy runs for') + f' {total} presentations of '
              f'{self.bumps} bumps', flush=True)
        deadline = time.monotonic() + self.phase_timeout
        shown, last = 0, None
        while not done(last):
            mon.spin_once()
            self.check_alive()
            if time.monotonic() > deadline:
                raise DemoError(f'phase {n} timed out after {self.phase_timeout:.0f} s')
            ps = mon.presentations if n == 1 else mon.policy_presentations()
            while len(ps) > shown:
                belief = mon.learned_at(ps[shown])
                if belief is None:
                    break
                shown += 1
                last = belief
                self.show_line(shown, total, ps[shown - 1], *belief)
        return shown, last

    def finish_lines(self, mon, ps, shown, total, last=None):
        """
        Print the lines of ``ps[shown:]``, the phase's own presentations, once each.

        Each waits (2 s at most in all) for what the learner said after it; returns the
        last line's ``(confidence, strategy)`` (``last``: that of the lines before).
        """
        deadline = time.monotonic() + 2.0
        while shown < len(ps):
            mon.spin_once()
            self.check_alive()
            belief = mon.learned_at(ps[shown])
            if belief is None and time.monotonic() < deadline:
                continue
            shown += 1
            last = belief or (mon.confidence, mon.show(mon.strategy))
            self.show_line(shown, total, ps[shown - 1], *last)
        return last

    @staticmethod
    def show_line(shown, total, p, confidence, strategy):
        """Print one presentation's line: its payoff, what the learner said after it."""
        print(f'  presentation {shown}/{total}: {p["payoff"] / len(p["decisions"]):7.2f}'
              f' per bump; learner strategy {strategy}, confidence {confidence:.3f}',
              flush=True)

    def summary(self, mon, wall):
        """Return the figures of both phases; keep the strategies 0-based on ``self``."""
        def mean_per_bump(ps):
            n = sum(len(p['decisions']) for p in ps)
            return sum(p['payoff'] for p in ps) / n if n else None

        def interval(ps):
            """90% interval of the mean payoff per bump, over the presentations."""
            v = per_bump(ps)
            if len(v) < 2:
                return None
            half = 1.645 * float(np.std(v, ddof=1)) / len(v) ** 0.5
            return [float(np.mean(v)) - half, float(np.mean(v)) + half]
        teach = [p for p in mon.presentations if p['t_end'] <= mon.switch_of(p)]
        self.learned = tuple(mon.strategy) if mon.strategy else None
        out = {'world': self.world,
               'presentations': len(teach),
               'strategy': (self.model.strategy_names(self.learned)
                            if self.learned else None),
               'strategy_index': [k + 1 for k in self.learned] if self.learned else None,
               'payoff_estimates': mon.payoffs,
               'operator_mean_payoff': mean_per_bump(teach),
               'operator_mean_payoff_interval': interval(teach),
               'policy_mean_payoff': mean_per_bump(mon.policy_presentations()),
               'policy_mean_payoff_interval': interval(mon.policy_presentations()),
               'phase1_ended': self.ended, 'confidence': self.confidence,
               'confidence_threshold': self.threshold, 'switch_time': self.switch,
               'model_file': self.model_path, 'room_file': self.room_path,
               'executor_strategy_index': ([k + 1 for k in mon.active]
                                           if mon.active else None),
               'exploration': self.exploration, 'drift_file': self.drift,
               'sensor': self.sensor, 'sessions': self.sessions, 'lockstep': self.lockstep,
               'command_horizon': self.horizon, 'lockstep_timeout': self.lockstep_timeout,
               'robots': [{'namespace': ns or '/', 'session': session,
                           'presentations': sum(p.get('session') == session
                                                for p in mon.presentations),
                           'strategy_index': ([k + 1 for k in mon.actives[ns]]
                                              if mon.actives.get(ns) else None)}
                          for ns, session in zip(self.namespaces, self.sessions)],
               'drift_at': self.drift_at or None, 'discover': self.discover,
               'context': self.args.context,
               'reaction_control': self.reaction_control,
               'reaction_turn_error_deg': turn_error_summary(mon.reaction_results),
               'executor_reactions': self.reaction_names(mon),
               'decided_by': self.decided_by(mon.presentations),
               'wall_seconds': wall, 'sim_seconds': mon.sim_now(),
               'speed_up': mon.sim_now() / wall if wall else None,
               'session_files': [str(self.out / f) for session in self.sessions
                                 for f in (session + '.jsonl', session)]}
        self.best = None
        if self.world == 'markov':
            best = brute_force(self.model.P, self.model.r)
            self.best = tuple(int(k) for k in best.strategy)
            out['true_strategy_index'] = [k + 1 for k in self.best]
            out['true_mean_payoff'] = best.mean_payoff
            if self.drift:
                after = load_model(self.drift)
                best = brute_force(after.P, after.r)
                out['true_strategy_index_after_drift'] = [int(k) + 1 for k in best.strategy]
                out['true_mean_payoff_after_drift'] = best.mean_payoff
        return out

    def reaction_names(self, mon):
        """Return the turns the executor runs at the end, by name (None before any)."""
        from bumper_mdp.robot.reactions import reaction_name
        turns = mon.reactions.get(self.namespaces[0])
        return [reaction_name(a) for a in turns] if turns else None

    @staticmethod
    def decided_by(presentations):
        """Count the decisions by who drove them (the mux's source names)."""
        counts = {}
        for p in presentations:
            for who in p.get('decided_by') or []:
                counts[who or 'nobody'] = counts.get(who or 'nobody', 0) + 1
        return counts


def run_demo(args):
    """``bumper-mdp demo``: returns the exit code (``args``: its parsed line)."""
    args = demo_options(args)
    demo = Demo(args)
    s = demo.main()
    print('\nsummary')
    print(f'  world {s["world"]}: {s["presentations"]} presentations taught')
    if s['discover']:
        turns = zip(demo.model.states, s['executor_reactions'] or [])
        print('  the executor runs ' + ', '.join(f'{state} -> {name}' for state, name in turns))
    elif demo.learned:
        print('  learned strategy '
              + describe_strategy(demo.learned, demo.model.states, demo.model.decisions))
    else:
        print('  learned strategy: none yet (not identifiable)')
    if demo.best:
        print(f'  true optimum {format_strategy(demo.best)} with V = '
              f'{s["true_mean_payoff"]:.2f}')
    print(f'  phase 1 ended: {s["phase1_ended"]} (confidence {s["confidence"]:.3f})')
    print('  decisions by who drove them: ' + (', '.join(
        f'{who} {n}' for who, n in s['decided_by'].items()) or 'not marked'))
    if s['drift_file']:
        after = s.get('true_strategy_index_after_drift')
        print(f'  the world changed to {s["drift_file"]} after {s["drift_at"]} presentations'
              + (f'; its optimum is {format_strategy([k - 1 for k in after])}' if after
                 else ''))
    for name in ('operator_mean_payoff', 'policy_mean_payoff'):
        v, ci = s[name], s[name + '_interval']
        print(f'  {name.replace("_", " ")} per bump: ' + ('n/a' if v is None else f'{v:.2f}')
              + (f' (90% interval {ci[0]:.2f} to {ci[1]:.2f})' if ci else ''))
    print(f'  {s["sim_seconds"]:.0f} s simulated in {s["wall_seconds"]:.1f} s '
          f'({s["speed_up"]:.0f}x real time); files: {", ".join(s["session_files"])}')
    (demo.out / 'summary.json').write_text(json.dumps(s, indent=2))
    if args.summary:
        Path(args.summary).write_text(json.dumps(s, indent=2))
        print(f'  summary written to {args.summary}')
    from bumper_mdp.app.report import draw
    print(f'  figure: {draw(demo.out)}')
    return 0
