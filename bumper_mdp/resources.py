"""Find the files shipped in ``config/`` from a source checkout or an install."""

from pathlib import Path
import sys

from bumper_mdp.core.errors import InputError


def config_dir():
    """``config/`` of the source tree, else ``<prefix>/share/bumper_mdp/config``."""
    here = Path(__file__).resolve().parent.parent / 'config'
    if here.is_dir():
        return here
    return Path(sys.prefix) / 'share' / 'bumper_mdp' / 'config'


def config_path(name):
    """Path of a shipped config file; InputError if it is not there."""
    path = config_dir() / name
    if not path.exists():
        raise InputError('config', name, f'not found in {config_dir()}')
    return path
