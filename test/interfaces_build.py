"""
Build the stand-in message packages of ``test/interfaces`` with rosidl, once.

Into ``.test-interfaces/<hash of their files>/install`` (kept between runs; a file
lock keeps two pytest workers from building at once), with ament_cmake and rosidl's
generators from the prefixes on AMENT_PREFIX_PATH (the venv, or a ROS install).
:func:`use` makes the packages importable in this process and returns the
environment a child process needs for them. ``scripts/test.sh`` builds them before
the tests start (``python test/interfaces_build.py``), while the machine is idle.
"""

import ctypes
import fcntl
import hashlib
import os
from pathlib import Path
import subprocess
import sys

ROOT = Path(__file__).resolve().parents[1]

SOURCES = ROOT / 'test' / 'interfaces'
PACKAGES = ('irobot_create_msgs', 'kobuki_ros_interfaces', 'tf2_msgs')


def build():
    """Return the install folder of the built packages (building them if needed)."""
    digest = hashlib.sha256(sys.version.encode())
    for path in sorted(SOURCES.rglob('*')):
        if path.is_file():
            digest.update(str(path.relative_to(SOURCES)).encode() + path.read_bytes())
    out = ROOT / '.test-interfaces' / digest.hexdigest()[:16]
    install = out / 'install'
    out.mkdir(parents=True, exist_ok=True)
    with open(out / 'lock', 'w') as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if (out / 'done').exists():
            return install
        prefixes = [p for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
        env = dict(os.environ, AMENT_PREFIX_PATH=os.pathsep.join([str(install)] + prefixes))
        for pkg in PACKAGES:
            build_dir = out / 'build' / pkg
            steps = [['cmake', '-S', str(SOURCES / pkg), '-B', str(build_dir),
                      f'-DCMAKE_INSTALL_PREFIX={install}', '-DBUILD_TESTING=OFF',
                      f'-DCMAKE_PREFIX_PATH={";".join([str(install)] + prefixes)}',
                      f'-DPython3_EXECUTABLE={sys.executable}'],
                     ['cmake', '--build', str(build_dir), '-j2'],
                     ['cmake', '--install', str(build_dir)]]
            for step in steps:
                done = subprocess.run(step, env=env, capture_output=True, text=True,
                                      timeout=600)
                assert done.returncode == 0, (step, done.stdout[-3000:], done.stderr[-3000:])
        (out / 'done').touch()
    return install


def use(install):
    """Make the built packages importable here; return the env a child process needs."""
    lib = install / 'lib'
    site = next(lib.glob('python3*/site-packages'))
    env = {'PYTHONPATH': os.pathsep.join([str(site)] + [p for p in os.environ.get(
        'PYTHONPATH', '').split(os.pathsep) if p]),
           'LD_LIBRARY_PATH': os.pathsep.join(
               [str(lib)] + [p for p in os.environ.get('LD_LIBRARY_PATH', '').split(
                   os.pathsep) if p]),
           'AMENT_PREFIX_PATH': os.pathsep.join(
               [str(install)] + [p for p in os.environ.get('AMENT_PREFIX_PATH', '').split(
                   os.pathsep) if p])}
    os.environ['LD_LIBRARY_PATH'] = env['LD_LIBRARY_PATH']  # rosidl looks it up at run time
    os.environ['AMENT_PREFIX_PATH'] = env['AMENT_PREFIX_PATH']
    if str(site) not in sys.path:
        sys.path.insert(0, str(site))
    # the loader read LD_LIBRARY_PATH when this process started: load the libraries
    # the packages' Python modules need by hand, each once, visible to what follows
    pending = sorted(lib.glob('lib*.so'))
    for _ in range(len(pending)):
        left = []
        for so in pending:
            try:
                ctypes.CDLL(str(so), mode=ctypes.RTLD_GLOBAL)
            except OSError:
                left.append(so)  # needs one not loaded yet
        pending = left
    return env


if __name__ == '__main__':
    print(f'test message packages: {build()}')
