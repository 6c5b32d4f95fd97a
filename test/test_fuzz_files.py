"""Generated snapshots, model and room files: each is taken or refused in one clear error."""

import copy
import json

from hypothesis import given, HealthCheck, settings, strategies as st
import numpy as np
import yaml

from bumper_mdp.io.errors import InputError
from bumper_mdp.mdp.model import load_model
from bumper_mdp.mdp.operator import simulate
from bumper_mdp.mdp.session import LearningSession
from bumper_mdp.sim.room import load_room
from conftest import ROOT, TABLE1

SETTINGS = settings(max_examples=200, deadline=None, derandomize=True,
                    suppress_health_check=list(HealthCheck))

#: Any JSON value, a little nested.
JSON = st.recursive(
    st.one_of(st.none(), st.booleans(), st.integers(-10**20, 10**20),
              st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=8)),
    lambda inner: st.one_of(st.lists(inner, max_size=4),
                            st.dictionaries(st.text(max_size=6), inner, max_size=4)),
    max_leaves=12)


def paths(obj, prefix=()):
    """Yield every path into a nested dict or list, leaves and branches."""
    yield prefix
    if isinstance(obj, dict):
        for k, v in obj.items():
            yield from paths(v, prefix + (k,))
    elif isinstance(obj, list):
        for n, v in enumerate(obj[:6]):
            yield from paths(v, prefix + (n,))


def replaced(obj, path, value):
    """Return a copy of ``obj`` with the value at ``path`` swapped (the whole, for ())."""
    if not path:
        return value
    out = copy.deepcopy(obj)
    node = out
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return out


def snapshot():
    model = load_model(TABLE1)
    session = LearningSession(2, 2)
    ps = simulate(model, 15, 30, np.random.default_rng(0), step_noise=1.0,
                  with_step_payoffs=True)
    for q, p in enumerate(ps):
        session.offer(p if q % 2 else p.totals_only())
    return json.loads(json.dumps(session.to_dict()))


SNAPSHOT = snapshot()
SNAPSHOT_PATHS = list(paths(SNAPSHOT))


@SETTINGS
@given(st.sampled_from(SNAPSHOT_PATHS), JSON)
def test_a_crafted_snapshot_is_taken_or_refused_by_name(path, value):
    data = replaced(SNAPSHOT, path, value)
    try:
        session = LearningSession.from_dict(data, 2, 2)
    except InputError:
        return
    session.est.r_hat  # what it took it can use
    assert np.isfinite(session.est.rls.theta).all()


def model_dict():
    return yaml.safe_load(TABLE1.read_text())


def room_dict():
    return yaml.safe_load((ROOT / 'config' / 'rooms' / 'l_shaped.yaml').read_text())


MODEL, ROOM = model_dict(), room_dict()


@SETTINGS
@given(st.data())
def test_a_crafted_model_or_room_file_is_taken_or_refused_by_name(tmp_path_factory, data):
    which = data.draw(st.sampled_from(['model', 'room']))
    base = MODEL if which == 'model' else ROOM
    text = yaml.safe_dump(replaced(base, data.draw(st.sampled_from(list(paths(base)))),
                                   data.draw(JSON)))
    if data.draw(st.booleans()):  # and text that may not even be YAML
        cut = data.draw(st.integers(0, len(text)))
        text = text[:cut] + data.draw(st.text(max_size=10)) + text[cut:]
    path = tmp_path_factory.mktemp('fuzz') / f'{which}.yaml'
    path.write_text(text)
    try:
        (load_model if which == 'model' else load_room)(path)
    except InputError as e:
        assert str(e) and '\n' not in str(e)[:300]
