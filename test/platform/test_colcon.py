# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The ROS-native build path: ``colcon build --base-paths . msg_defs``.

Run with colcon from PyPI inside the venv (whose prefix holds the ROS 2 Jazzy
wheels, standing for /opt/ros/jazzy), then checks what ``source install/setup.bash && ros2
run fcw_ros <exe>`` relies on.

The build and install bases are ``build/colcon_test/`` (``make clean`` removes them), so
that a second run of the suite is the incremental build a colcon user gets after
an edit (about 10 s) rather than the whole build of fcw_msgs again (about 75 s of one core):
a fresh clone, as CI runs it, builds everything from nothing.
"""

from __future__ import annotations

import fcntl
import os
from pathlib import Path
import shutil
import subprocess
import sys

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.slow
def test_colcon_builds_both_packages(tmp_path: Path) -> None:
    colcon = Path(sys.prefix) / 'bin' / 'colcon'
    if not colcon.exists():
        pytest.skip('colcon is not installed in this environment')
    env = dict(os.environ)
    env['PATH'] = f'{Path(sys.prefix) / "bin"}{os.pathsep}{env.get("PATH", "")}'
    # What `source /opt/ros/jazzy/setup.bash` does in a ROS installation.
    env['CMAKE_PREFIX_PATH'] = sys.prefix
    env['AMENT_PREFIX_PATH'] = sys.prefix
    env['COLCON_HOME'] = str(tmp_path / 'colcon_home')
    base = ROOT / 'build' / 'colcon_test'
    base.mkdir(parents=True, exist_ok=True)
    install = base / 'install'
    with open(base / '.lock', 'w') as lock:    # two test sessions of one checkout take turns
        fcntl.flock(lock, fcntl.LOCK_EX)
        done = subprocess.run(
            [str(colcon), '--log-base', str(tmp_path / 'log'), 'build', '--base-paths', '.',
             'msg_defs', '--build-base', str(base / 'build'), '--install-base', str(install),
             '--event-handlers', 'console_direct-'],
            cwd=ROOT, env=env, capture_output=True, text=True, timeout=600, check=False)
        assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
        assert 'Summary: 2 packages finished' in done.stdout
        index = install / 'fcw_ros' / 'share' / 'ament_index' / 'resource_index' / 'packages'
        assert (index / 'fcw_ros').is_file()
        assert (install / 'fcw_ros' / 'lib' / 'fcw_ros' / 'sweep').is_file()
        assert (install / 'fcw_ros' / 'share' / 'fcw_ros' / 'package.xml').is_file()
        assert list((install / 'fcw_msgs').rglob('_scenario.py'))
        setup_bash = install / 'setup.bash'
        assert setup_bash.is_file()
        if shutil.which('bash'):
            probe = subprocess.run(
                ['bash', '-c', f'source {setup_bash} && echo "$AMENT_PREFIX_PATH"'],
                env=env, capture_output=True, text=True, timeout=60, check=False)
            assert str(install / 'fcw_ros') in probe.stdout
