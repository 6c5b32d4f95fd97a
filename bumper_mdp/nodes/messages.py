"""
Messages and the records they carry: every conversion between the two, in one place.

Topic layouts (docs/interfaces.md has the whole topic contract):

* ``strategy`` / ``active_strategy`` / ``best_strategy`` / ``next_demonstration``:
  ``std_msgs/Int32MultiArray``, one dim labelled ``state`` of size m; ``data[i]`` is
  the 0-based decision in 0-based state ``i``.
* ``reaction_strategy`` / ``active_reactions``: ``std_msgs/Float64MultiArray``, one dim
  ``state``; ``data[i]`` is the turn (rad, + = left) in state ``i``.
* ``payoff_estimates``: ``std_msgs/Float64MultiArray`` dims ``decision`` (K) x
  ``state`` (m), row-major: ``r_hat[k, i]``.
* ``transition_estimates``: dims ``decision`` x ``state`` x ``next_state``.
* ``mean_payoff_interval``: ``std_msgs/Float64MultiArray``, one dim ``bound`` of size
  2, ``[lo, hi]``; ``confidence``: ``std_msgs/Float64``, a probability.
* ``near_confidence``: ``std_msgs/Float64``, the probability that ``best_strategy`` is
  within the learner's ``tolerance`` of the optimum. ``near_optimal``:
  ``std_msgs/Int32MultiArray`` dims ``strategy`` (n) x ``state`` (m), row-major: row 0
  is ``best_strategy``, the rows after it its ties (each at least even odds to be
  within the tolerance too), likeliest first.
* ``learned_presentations``: ``std_msgs/String``, JSON, per source ``taken``,
  ``last`` and ``missing``.
* ``presentations``: ``std_msgs/String``, one presentation as JSON
  (:func:`bumper_mdp.io.presentations.presentation_from_obj` reads it).
* ``/diagnostics``: ``diagnostic_msgs/DiagnosticArray``, one status, its values as
  strings.
* ``reaction_result``: ``std_msgs/Float64MultiArray``, one dim ``field`` of size 7:
  ``[state, decision, commanded turn (rad), measured turn (rad), backed up (m),
  duration (s), ending]``, state and decision 0-based, the ending 0-based in
  ``robot.reactions.ENDINGS``.

A conversion from a message checks it and raises InputError naming the field.
"""

import math
from typing import Any, Dict, Iterable, List, Sequence, Tuple

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from std_msgs.msg import Float64MultiArray, Int32MultiArray, MultiArrayDimension

from bumper_mdp.io.errors import InputError
from bumper_mdp.robot.reactions import ENDINGS, ReactionResult


def labelled_array(msg_type: Any, values: Iterable[Any],
                   dims: Sequence[Tuple[str, int]]) -> Any:
    """Fill a ``*MultiArray`` with row-major ``values`` and ``(label, size)`` dims."""
    msg = msg_type()
    stride = 1
    for _, size in dims:
        stride *= size
    for label, size in dims:
        msg.layout.dim.append(MultiArrayDimension(label=label, size=size, stride=stride))
        stride //= max(size, 1)
    msg.layout.data_offset = 0
    msg.data = list(values)
    return msg


def float_array(array: Any, labels: Sequence[str]) -> Float64MultiArray:
    """``Float64MultiArray`` of a numpy array with one label per axis."""
    return labelled_array(Float64MultiArray, [float(v) for v in array.ravel()],
                          list(zip(labels, array.shape)))


def diagnostic_array(name: str, ok: bool, message: str, values: Dict[str, Any],
                     stamp: Any) -> DiagnosticArray:
    """``DiagnosticArray`` of one status: OK or WARN, a key-value pair per ``values`` item."""
    status = DiagnosticStatus(level=DiagnosticStatus.OK if ok else DiagnosticStatus.WARN,
                              name=name, hardware_id='bumper_mdp', message=message,
                              values=[KeyValue(key=k, value=str(v))
                                      for k, v in values.items()])
    msg = DiagnosticArray(status=[status])
    msg.header.stamp = stamp
    return msg


def stamp_s(stamp: Any) -> float:
    """Return a builtin_interfaces/Time as seconds."""
    return float(stamp.sec + stamp.nanosec * 1e-9)


def strategy_msg(strategy: Sequence[int]) -> Int32MultiArray:
    """``Int32MultiArray`` of a 0-based strategy (dim ``state``)."""
    return labelled_array(Int32MultiArray, [int(k) for k in strategy],
                          [('state', len(strategy))])


def strategies_msg(strategies: Sequence[Sequence[int]], m: int) -> Int32MultiArray:
    """``Int32MultiArray`` of 0-based strategies: dims ``strategy`` x ``state`` (m)."""
    return labelled_array(Int32MultiArray, [int(k) for f in strategies for k in f],
                          [('strategy', len(strategies)), ('state', m)])


def strategies_from_msg(msg: Any, states: Sequence[str],
                        decisions: Sequence[str]) -> Tuple[Tuple[int, ...], ...]:
    """Validate a ``near_optimal`` message; return its 0-based strategies, or InputError."""
    rows = array_from_msg(msg, ('strategy', 'state'))
    if rows and len(rows[0]) != len(states):
        raise InputError('layout.dim[1].size', len(rows[0]), f'must be {len(states)} states')
    return tuple(decisions_of(row, states, decisions, n * len(states))
                 for n, row in enumerate(rows))


def per_state(msg: Any, states: Sequence[str], what: str) -> List[Any]:
    """Return the data of a message with one dim ``state``, one ``what`` per state."""
    dims = list(msg.layout.dim)
    if len(dims) != 1 or dims[0].label != 'state':
        raise InputError('layout.dim', [d.label for d in dims],
                         "must be one dimension labelled 'state'")
    data = list(msg.data)
    if len(data) != len(states) or dims[0].size != len(states):
        raise InputError('data', data, f'must have one {what} per state '
                         f'({len(states)}: {list(states)})')
    return data


def strategy_from_msg(msg: Any, states: Sequence[str],
                      decisions: Sequence[str]) -> Tuple[int, ...]:
    """Validate a strategy message; returns the 0-based tuple or raises InputError."""
    return decisions_of(per_state(msg, states, 'decision'), states, decisions)


def decisions_of(row: Sequence[Any], states: Sequence[str], decisions: Sequence[str],
                 first: int = 0) -> Tuple[int, ...]:
    """
    Return a row of 0-based decisions, one per state, as a tuple; InputError if one is none.

    ``first``: the row's first index in the message's ``data`` (named in the error).
    """
    for i, k in enumerate(row):
        if not 0 <= k < len(decisions):
            raise InputError(f'data[{first + i}]', k, f'unknown decision for state '
                             f'{states[i]!r}, expected 0..{len(decisions) - 1}')
    return tuple(int(k) for k in row)


def reactions_msg(angles: Sequence[float]) -> Float64MultiArray:
    """``Float64MultiArray`` of a reaction strategy: dim ``state``, the turn (rad) per state."""
    return labelled_array(Float64MultiArray, [float(a) for a in angles],
                          [('state', len(angles))])


def reactions_from_msg(msg: Any, states: Sequence[str],
                       limits: Tuple[float, float] = (-math.pi, math.pi)
                       ) -> Tuple[float, ...]:
    """Validate a reaction strategy message; returns the turns (rad) or raises InputError."""
    data = per_state(msg, states, 'turn')
    lo, hi = limits
    for i, a in enumerate(data):
        if not math.isfinite(a) or not lo - 1e-9 <= a <= hi + 1e-9:
            raise InputError(f'data[{i}]', a, f'the turn for state {states[i]!r} must be '
                             f'within the executor\'s turn_limits [{lo:.4g}, {hi:.4g}] rad')
    return tuple(float(a) for a in data)


def reaction_result_msg(state: int, decision: int,
                        result: ReactionResult) -> Float64MultiArray:
    """``Float64MultiArray`` of one reaction's ``ReactionResult`` (dim ``field``)."""
    return labelled_array(Float64MultiArray, [
        float(state), float(decision), result.commanded_turn, result.measured_turn,
        result.backed_up, result.duration, float(ENDINGS.index(result.ended))],
        [('field', 7)])


def reaction_result_from_msg(msg: Any) -> Tuple[int, int, ReactionResult]:
    """Return ``(state, decision, ReactionResult)`` of a ``reaction_result`` message."""
    data = [v for row in array_from_msg(msg, ['field']) for v in row]
    if len(data) != 7 or not all(math.isfinite(v) for v in data):
        raise InputError('data', list(data), 'must be 7 finite numbers')
    if not 0 <= data[6] < len(ENDINGS) or data[6] != int(data[6]):
        raise InputError('data[6]', data[6], f'must be an ending 0..{len(ENDINGS) - 1}')
    return int(data[0]), int(data[1]), ReactionResult(
        data[2], data[3], data[4], data[5], ENDINGS[int(data[6])])


def array_from_msg(msg: Any, labels: Sequence[str]) -> List[List[Any]]:
    """Return the data of a labelled ``*MultiArray`` as rows: a list per leading index."""
    dims = list(msg.layout.dim)
    if [d.label for d in dims] != list(labels):
        raise InputError('layout.dim', [d.label for d in dims], f'must be {list(labels)}')
    data = list(msg.data)
    size = 1
    for d in dims:
        size *= d.size
    if len(data) != size or not dims:
        raise InputError('data', f'{len(data)} entries', f'must be {size} (the dims)')
    inner = size // max(dims[0].size, 1)
    return [data[k * inner:(k + 1) * inner] for k in range(dims[0].size)]


def yaw_of(q: Any) -> float:
    """Return the heading of a ``geometry_msgs/Quaternion`` (rad, REP 103)."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def set_yaw(q: Any, yaw: float) -> None:
    """Set a ``geometry_msgs/Quaternion`` to a heading about z (rad)."""
    q.z = math.sin(yaw / 2)
    q.w = math.cos(yaw / 2)
