"""
Find the files the package ships (``config/``, ``launch/``) and its install prefix.

Installed (colcon, or the venv laid out as an ament prefix) they are found through
the ament index, as ``ros2 launch`` finds them: ``<prefix>/share/bumper_mdp``. Run
from a source checkout (the package directory has ``package.xml`` beside it) the
checkout's own ``config/`` is used, so code and data come from the same tree.
"""

from pathlib import Path
from typing import Optional

from bumper_mdp.io.errors import InputError

PACKAGE = 'bumper_mdp'
_SOURCE = Path(__file__).resolve().parent.parent


def _ament(function: str) -> Path:
    try:
        from ament_index_python import packages
        return Path(getattr(packages, function)(PACKAGE))
    except (ImportError, LookupError, ValueError, OSError) as e:
        own = _own_prefix()
        if own is not None:  # nothing sourced: the prefix this copy is installed in
            return own / 'share' / PACKAGE if function == 'get_package_share_directory' \
                else own
        raise InputError('AMENT_PREFIX_PATH', _env_prefixes(), f'{PACKAGE} is not in the '
                         f'ament index ({type(e).__name__}): source install/setup.bash '
                         'or scripts/setup-venv.sh') from None


def _own_prefix() -> Optional[Path]:
    """
    Return the ament prefix this copy of the package is installed in, or None.

    ``<prefix>/lib/python3.X/site-packages/bumper_mdp``, with the package's marker in
    ``<prefix>/share/ament_index/resource_index/packages``: how a command called by
    its path (``.venv/bin/bumper-mdp``, ``install/bumper_mdp/bin/...``) with nothing
    sourced still finds what it ships.
    """
    here = Path(__file__).resolve().parent
    for candidate in here.parents:
        if (candidate / 'share' / 'ament_index' / 'resource_index' / 'packages' /
                PACKAGE).is_file():
            return candidate
    return None


def _env_prefixes() -> str:
    import os
    return os.environ.get('AMENT_PREFIX_PATH', '')


def share_dir() -> Path:
    """Return the share directory: the source checkout, else the ament index's."""
    if (_SOURCE / 'package.xml').is_file() and (_SOURCE / 'config').is_dir():
        return _SOURCE
    return _ament('get_package_share_directory')


def prefix() -> Path:
    """Return the install prefix holding ``lib/bumper_mdp/<name>`` (ament index)."""
    return _ament('get_package_prefix')


def config_dir() -> Path:
    """``config/`` of the package."""
    return share_dir() / 'config'


def config_path(name: str) -> Path:
    """Path of a shipped config file; InputError if it is not there."""
    path = config_dir() / name
    if not path.exists():
        raise InputError('config', name, f'not found in {config_dir()}')
    return path
