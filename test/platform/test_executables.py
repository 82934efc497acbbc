# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Every executable resolves the way ``ros2 run fcw_ros <exe>`` resolves it, and runs.

``ros2 run`` asks the ament index for the package prefix (a marker file in
``<prefix>/share/ament_index/resource_index/packages``), then runs
``<prefix>/lib/<package>/<exe>``. ``source install/setup.bash`` puts the prefix on
AMENT_PREFIX_PATH; the venv set-up puts it at the venv prefix.
"""

from __future__ import annotations

import configparser
import os
from pathlib import Path
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _console_scripts() -> list[str]:
    """Executables declared by setup.py (via the egg-info the install step wrote)."""
    entry_points = configparser.ConfigParser()
    entry_points.read(ROOT / 'fcw_ros.egg-info' / 'entry_points.txt')
    return sorted(entry_points['console_scripts'])


EXECUTABLES = _console_scripts()


def _ament_env() -> dict[str, str]:
    env = dict(os.environ)
    prefixes = [p for p in env.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
    if sys.prefix not in prefixes:
        prefixes.insert(0, sys.prefix)
    env['AMENT_PREFIX_PATH'] = os.pathsep.join(prefixes)
    return env


def _resolve(executable: str) -> Path:
    from ament_index_python.packages import get_package_prefix

    env = _ament_env()
    old = os.environ.get('AMENT_PREFIX_PATH')
    os.environ['AMENT_PREFIX_PATH'] = env['AMENT_PREFIX_PATH']
    try:
        prefix = Path(get_package_prefix('fcw_ros'))
    finally:
        if old is None:
            del os.environ['AMENT_PREFIX_PATH']
        else:
            os.environ['AMENT_PREFIX_PATH'] = old
    return prefix / 'lib' / 'fcw_ros' / executable


def test_setup_declares_the_mission_executables() -> None:
    expected = {'sweep', 'case_player', 'sensor', 'fcw', 'driver_model', 'evaluator'}
    assert expected <= set(EXECUTABLES)


@pytest.mark.parametrize('executable', EXECUTABLES)
def test_executable_resolves_like_ros2_run_and_shows_help(executable: str) -> None:
    path = _resolve(executable)
    assert path.is_file(), f'{path} missing'
    assert os.access(path, os.X_OK), f'{path} not executable'
    done = subprocess.run([str(path), '--help'], capture_output=True, text=True, timeout=60,
                          env=_ament_env(), check=False)
    assert done.returncode == 0, done.stderr[-2000:]
    assert 'usage' in (done.stdout + done.stderr).lower()


def test_package_metadata_says_apache_2() -> None:
    tree = ET.parse(ROOT / 'package.xml')
    assert tree.getroot().attrib['format'] == '3'
    assert tree.findtext('license') == 'Apache-2.0'
    assert tree.findtext('name') == 'fcw_ros'
    assert tree.findtext('export/build_type') == 'ament_python'
    assert 'Apache License' in (ROOT / 'LICENSE').read_text()
    assert "license='Apache-2.0'" in (ROOT / 'setup.py').read_text()
    msgs = ET.parse(ROOT / 'msg_defs' / 'package.xml')
    assert msgs.findtext('license') == 'Apache-2.0'
    assert msgs.findtext('member_of_group') == 'rosidl_interface_packages'
