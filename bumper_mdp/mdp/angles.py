"""Turn angles on the circle: wrapping, and the check of one turn angle per decision."""

import math
from typing import Any, Iterable, List, Sequence

from bumper_mdp.io.errors import InputError


def wrap_angle(a: float) -> float:
    """Wrap an angle to [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def check_turn_angles(turn_angles: Iterable[Any], decisions: Sequence[str]) -> List[float]:
    """Validate one finite turn angle per decision; InputError names the field."""
    try:
        angles = [float(a) for a in turn_angles]
    except (TypeError, ValueError):
        raise InputError('turn_angles', turn_angles, 'must be a list of numbers') from None
    if len(angles) != len(decisions):
        raise InputError('turn_angles', list(turn_angles), f'needs one angle per decision '
                         f'({len(decisions)}: {list(decisions)})')
    for k, a in enumerate(angles):
        if not math.isfinite(a) or abs(a) > math.pi:
            raise InputError(f'turn_angles[{k}]', a, 'must be finite, within [-pi, pi]')
        for j in range(k):
            if abs(wrap_angle(a - angles[j])) < 1e-3:
                raise InputError(f'turn_angles[{k}]', a, f'must differ from turn_angles[{j}] '
                                 '(the recorder tells decisions apart by their angle)')
    return angles
