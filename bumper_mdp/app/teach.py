"""
``bumper-mdp teach``: teach the robot by hand in one terminal.

Starts the simulated robot (``base_sim``, room world), ``cmd_vel_mux``,
``teleop_recorder``, ``learner`` and ``policy_executor`` as node processes in the
background (their logs in ``<session_dir>/<session>.logs/``), then runs
``keyboard_teleop`` on this terminal, wired as the launch file wires it (``cmd_vel``
-> ``teleop_cmd_vel`` through the mux). The executor starts disabled and runs the
learner's ``best_strategy``, swapped in as the learner goes on: the teleop's ``r``
hands the robot to it, a driving key takes over. When you quit the teleop (``q``)
the nodes are stopped, and it prints where the recording is and what was learned
from it.

The learner's checkpoint is ``<session_dir>/<session>.learner.json``: one per
session, so a session never resumes another one's learning.
"""

from dataclasses import dataclass
import datetime
import os
import signal
import subprocess
import sys
import time

from bumper_mdp.app.processes import child_env, node_executable, NodeProcess, ros_arguments
from bumper_mdp.app.run_spec import LOCKSTEP_TIME_STEP, render, RunSpec
from bumper_mdp.io.errors import InputError, printable
from bumper_mdp.io.presentations import PAYOFFS
from bumper_mdp.sim.worlds import WORLDS

#: A first session that is worth it in about ten minutes: presentations of 8 bumps.
FIRST_SESSION_BUMPS = 8


def teach_worlds():
    """Return the worlds a person can teach in: those with walls to drive between."""
    return tuple(name for name, kind in WORLDS.items() if kind.scans)


@dataclass(frozen=True)
class TeachSettings:
    """What ``bumper-mdp teach`` was asked for."""

    world: str = 'room'             # one of teach_worlds(): room (kinematic), mujoco (physics)
    room: str = ''                  # room YAML; empty: the shipped square room
    bumps: int = FIRST_SESSION_BUMPS
    payoff: str = 'useful_path'
    session_dir: str = 'sessions'
    session: str = ''               # empty: teach_<date>_<time>
    speed: float = 1.0              # simulated seconds per wall second
    seed: int = 0

    def check(self):
        """Refuse settings that cannot work, naming the option."""
        if self.world not in teach_worlds():
            raise InputError('--world', self.world, f'must be one of {list(teach_worlds())}')
        if WORLDS[self.world].free_running and self.speed != 1.0:
            raise InputError('--speed', self.speed, f'the {self.world} world runs at real '
                             'time, free-running as a robot: only --speed 1')
        if self.bumps < 1:
            raise InputError('--bumps', self.bumps, 'must be >= 1')
        if self.payoff not in PAYOFFS:
            raise InputError('--payoff', self.payoff, f'must be one of {list(PAYOFFS)}')
        if not 0.05 <= self.speed <= 20.0:
            raise InputError('--speed', self.speed, 'must be within 0.05..20 (x real time)')
        if self.room and not os.path.isfile(self.room):
            raise InputError('--room', self.room, 'no such file')
        return self


def teach_spec(settings, session):
    """
    Return the run a teaching session starts: the keyboard teleop teaches.

    At ``--speed 1`` the world runs free on the wall clock, as a robot; at any other
    speed the kinematic world is lock-stepped on simulated time, so what the keys
    command is what the robot does however busy the machine is. Either way the
    reactions close on odometry. The executor waits for the teleop's ``r`` key and
    runs what the learner believes best (``best_strategy``), not an explored
    strategy: the person hands the robot to what it learned.
    """
    sim = settings.speed != 1.0
    return RunSpec(
        operator='keyboard', world=settings.world, room_file=settings.room,
        seed=settings.seed, use_sim_time=sim, lockstep=sim,
        real_time_factor=settings.speed, time_step=LOCKSTEP_TIME_STEP if sim else None,
        bumps=settings.bumps, payoff=settings.payoff, session_dir=settings.session_dir,
        session_name=session,
        checkpoint=os.path.join(settings.session_dir, session + '.learner.json'),
        executor_enabled=False, executor_follows='best_strategy', release_after=0.0)


def session_nodes(settings, session):
    """Return the session's nodes by name (:class:`NodeRun`), as :func:`render` gives them."""
    return {run.executable: run for run in render(teach_spec(settings, session))}


def node_parameters(settings, session):
    """Return each node's parameters (``-p`` overrides) for a teaching session."""
    return {name: run.parameters for name, run in session_nodes(settings, session).items()}


def teleop_command(teleop):
    """Return the keyboard_teleop command line of a session, wired as the launch does."""
    return [node_executable('keyboard_teleop')] + ros_arguments(
        teleop.parameters, remaps=teleop.node.remaps)


def run_teach(settings, out=sys.stdout):
    """Run a teaching session; returns the exit code."""
    settings.check()
    if not sys.stdin.isatty():
        raise InputError('stdin', 'not a terminal', 'bumper-mdp teach needs a terminal '
                         '(the keyboard teleop reads your keys)')
    session = settings.session or datetime.datetime.now().strftime('teach_%Y%m%d_%H%M%S')
    os.makedirs(settings.session_dir, exist_ok=True)
    logs = os.path.join(settings.session_dir, session + '.logs')
    nodes = session_nodes(settings, session)
    procs, code = [], None

    def hang_up(signum, frame):  # the terminal closed: stop the nodes all the same
        raise SystemExit(128 + signum)
    for sig in (signal.SIGHUP, signal.SIGTERM):
        signal.signal(sig, hang_up)
    failed = None
    try:
        for name in ('base_sim', 'cmd_vel_mux', 'teleop_recorder', 'learner',
                     'policy_executor'):
            run = nodes[name]
            procs.append(NodeProcess(name, logs, run.parameters, remaps=run.node.remaps))
        failed = wait_started(procs)
        if failed is None:
            teleop = subprocess.Popen(teleop_command(nodes['keyboard_teleop']),
                                      env=child_env(logs))
            failed = watch(teleop, procs)
            code = teleop.returncode
    finally:
        stop_session(procs)
    if failed is not None:
        print(f'bumper-mdp teach: error: {failed.name} exited with code '
              f'{failed.proc.returncode}: {last_error(failed.output())} (its log: '
              f'{failed.log_path})', file=sys.stderr)
        return 2 if code is None else 1
    jsonl = os.path.join(settings.session_dir, session + '.jsonl')
    print(f'teaching ended (keyboard_teleop exit {code}); the recording: {jsonl} and the '
          f'rosbag2 {os.path.join(settings.session_dir, session)}/; node logs in {logs}/',
          file=out)
    if os.path.exists(jsonl) and os.path.getsize(jsonl) > 0:
        summary(jsonl, out)
    else:
        print('no presentation was finished', file=out)
    return 0 if code == 0 else 1


#: How long the nodes have to come up before the screen asks for keys (s), and how
#: often the session checks that they still run.
START_WAIT, WATCH_PERIOD = 2.0, 0.2


def wait_started(procs, seconds=START_WAIT):
    """Wait ``seconds`` for the nodes to start; return the first that exited, or None."""
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        for p in procs:
            if not p.alive():
                return p
        time.sleep(WATCH_PERIOD)
    return next((p for p in procs if not p.alive()), None)


def watch(teleop, procs):
    """
    Wait for the teleop to end; return the node that exited meanwhile, if one did.

    A node that dies mid-session ends it: the teleop gets SIGINT (it restores the
    terminal), rather than asking for keys that nothing records. Ctrl-C reaches the
    teleop too (one process group): the session then ends as with ``q``.
    """
    while teleop.poll() is None:
        try:
            dead = next((p for p in procs if not p.alive()), None)
            if dead is not None:
                teleop.send_signal(signal.SIGINT)
                try:
                    teleop.wait(10.0)
                except subprocess.TimeoutExpired:
                    teleop.kill()
                    teleop.wait()
                return dead
            time.sleep(WATCH_PERIOD)
        except KeyboardInterrupt:
            continue  # the teleop got it as well, and ends
    return None


def stop_session(procs):
    """
    Stop the recorder first, then the rest.

    The recorder keeps the presentation in progress as it stops (``ended_by: quit``,
    written to the session's JSONL): the summary learns it, and so does the
    session's learner when the session goes on (the recorder publishes its file
    again as it starts).
    """
    recorder = [p for p in procs if p.name == 'teleop_recorder']
    for p in recorder + [p for p in reversed(procs) if p not in recorder]:
        p.close()


def last_error(output):
    """Return a node's error line from its output (its last line mentioning one)."""
    lines = [line.strip() for line in output.splitlines() if line.strip()]
    errors = [line for line in lines if 'error' in line.lower()]
    return printable((errors or lines or ['(no output)'])[-1])[:300]


def summary(jsonl, out):
    """Print what the learner believes after the session's presentations."""
    from bumper_mdp.io.bag import read_presentations
    from bumper_mdp.mdp.inverse import learn
    from bumper_mdp.mdp.model import describe_strategy, format_strategy
    from bumper_mdp.mdp.posterior import belief, belief_rng
    from bumper_mdp.robot.reactions import DEFAULT_DECISIONS as decisions
    from bumper_mdp.robot.reactions import DEFAULT_STATES as states
    ps, _ = read_presentations(jsonl, states, decisions)
    est = learn(ps, len(states), len(decisions))
    if not est.presentations:
        return
    b = belief(est, belief_rng(0, est))
    ties = ', '.join(format_strategy(f) for f in b.ties)
    print(f'{est.presentations} presentations: the learner believes '
          f'{describe_strategy(b.strategy, states, decisions)}, '
          f'{b.near_confidence:.0%} sure it is within {b.tolerance:.0%} of the best'
          + (f' (tied with {ties})' if ties else ''), file=out)
