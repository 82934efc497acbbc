# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The suite's own set-up (test/conftest.py): one ROS domain per pytest process, xdist
workers included, and a schedule that names existing files."""

from __future__ import annotations

import fcntl
import os
from pathlib import Path
import subprocess
import sys
import tempfile

import pytest

TEST = Path(__file__).resolve().parents[1]
ROOT = TEST.parent


def _suite_conftest(config: pytest.Config) -> object:
    for plugin in config.pluginmanager.get_plugins():
        if Path(str(getattr(plugin, '__file__', ''))) == TEST / 'conftest.py':
            return plugin
    raise AssertionError('test/conftest.py is not loaded')


def test_every_file_scheduled_first_exists(pytestconfig: pytest.Config) -> None:
    names = _suite_conftest(pytestconfig).LONGEST_FIRST  # type: ignore[attr-defined]
    assert len(set(names)) == len(names)
    missing = [n for n in names if not (TEST / n).is_file()]
    assert not missing, f'LONGEST_FIRST names files that do not exist: {missing}'


def test_this_process_holds_the_lock_of_its_domain(pytestconfig: pytest.Config) -> None:
    """The domain in ROS_DOMAIN_ID is locked, and by this process: a second lock on it fails
    while the conftest's handle holds it (an xdist worker claims its own, not its
    controller's)."""
    held = _suite_conftest(pytestconfig)._HELD_LOCKS  # type: ignore[attr-defined]
    if not held:
        if 'PYTEST_XDIST_WORKER' in os.environ:
            raise AssertionError('an xdist worker claimed no ROS domain of its own')
        pytest.skip('FCW_ROS_TEST_DOMAIN_ID was set from outside: nothing claimed here')
    domain = os.environ['ROS_DOMAIN_ID']
    assert Path(held[0].name).name == f'{domain}.lock'
    with open(Path(tempfile.gettempdir()) / 'fcw_ros_test_domains' / f'{domain}.lock',
              'w') as other, pytest.raises(BlockingIOError):
        fcntl.flock(other, fcntl.LOCK_EX | fcntl.LOCK_NB)


def test_xdist_workers_claim_different_domains(tmp_path: Path) -> None:
    """Two workers of one ``pytest -n 2`` run (with this suite's conftest), each writing
    down its domain: one id each, two different ids."""
    pytest.importorskip('xdist')
    probe = tmp_path / 'test_probe.py'
    probe.write_text(
        'import os, pytest\n'
        '@pytest.mark.parametrize("n", range(8))\n'
        'def test_domain(n):\n'
        '    with open(os.environ["PROBE_OUT"], "a") as f:\n'
        '        f.write(os.environ["PYTEST_XDIST_WORKER"] + " " + os.environ["ROS_DOMAIN_ID"]\n'
        '                + " " + os.environ["FCW_ROS_TEST_DOMAIN_ID"] + "\\n")\n'
        '    import time; time.sleep(0.3)\n')
    (tmp_path / 'conftest.py').write_text((TEST / 'conftest.py').read_text())
    out = tmp_path / 'domains.txt'
    env = {k: v for k, v in os.environ.items()
           if k not in ('FCW_ROS_TEST_DOMAIN_ID', 'PYTEST_XDIST_WORKER')}
    env['PROBE_OUT'] = str(out)
    done = subprocess.run([sys.executable, '-m', 'pytest', '-q', '-p', 'no:cacheprovider',
                           '-n', '2', '--dist', 'load', str(probe)], cwd=tmp_path, env=env,
                          capture_output=True, text=True, timeout=300, check=False)
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    seen: dict[str, set[str]] = {}
    for line in out.read_text().splitlines():
        worker, domain, exported = line.split()
        assert domain == exported
        seen.setdefault(worker, set()).add(domain)
    assert sorted(seen) == ['gw0', 'gw1'], seen
    domains = [d for ds in seen.values() for d in ds]
    assert len(domains) == 2 and len(set(domains)) == 2, seen
