"""
Find the files the package ships (``config/``, ``launch/``) and its install prefix.

Installed (colcon, or the venv laid out as an ament prefix) they are found through
the ament index, as ``ros2 launch`` finds them: ``<prefix>/share/bumper_mdp``. Run
from a source checkout (the package directory has ``package.xml`` beside it) the
checkout's own ``config/`` is used, so code and data come from the same tree.
"""

from pathlib import Path

from bumper_mdp.core.errors import InputError

PACKAGE = 'bumper_mdp'
_SOURCE = Path(__file__).resolve().parent.parent


def _ament(function):
    try:
        from ament_index_python import packages
        return Path(getattr(packages, function)(PACKAGE))
    except (ImportError, LookupError, ValueError) as e:
        raise InputError('AMENT_PREFIX_PATH', _env_prefixes(), f'{PACKAGE} is not in the '
                         f'ament index ({type(e).__name__}): source install/setup.bash '
                         'or scripts/setup-venv.sh') from None


def _env_prefixes():
    import os
    return os.environ.get('AMENT_PREFIX_PATH', '')


def share_dir():
    """Return the share directory: the source checkout, else the ament index's."""
    if (_SOURCE / 'package.xml').is_file() and (_SOURCE / 'config').is_dir():
        return _SOURCE
    return _ament('get_package_share_directory')


def prefix():
    """Return the install prefix holding ``lib/bumper_mdp/<name>`` (ament index)."""
    return _ament('get_package_prefix')


def config_dir():
    """``config/`` of the package."""
    return share_dir() / 'config'


def config_path(name):
    """Path of a shipped config file; InputError if it is not there."""
    path = config_dir() / name
    if not path.exists():
        raise InputError('config', name, f'not found in {config_dir()}')
    return path
