# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Session-wide test set-up: DDS isolation; small and read-only file systems for output tests.

Each pytest session takes a ROS domain id of its own (held by a file lock for the
session's lifetime, so two sessions on one machine never share one) and limits
discovery to this host, before anything imports rclpy. Subprocesses started by the
tests inherit both variables. Under pytest-xdist (``make test`` runs ``-n``) each worker
is a session of its own: it claims its own domain id rather than the one it inherits
from the controller, so two workers' nodes never see each other.
"""

from __future__ import annotations

from collections.abc import Iterator
import fcntl
import os
from pathlib import Path
import subprocess
import tempfile
from typing import IO

import pytest

_DOMAIN_RANGE = range(40, 101)
#: The open lock file of the claimed domain id, held until the session's process ends.
_HELD_LOCKS: list[IO[str]] = []


def _claim_domain_id() -> int:
    lock_dir = Path(tempfile.gettempdir()) / 'fcw_ros_test_domains'
    lock_dir.mkdir(exist_ok=True)
    start = os.getpid() % len(_DOMAIN_RANGE)
    for offset in range(len(_DOMAIN_RANGE)):
        domain = _DOMAIN_RANGE[(start + offset) % len(_DOMAIN_RANGE)]
        handle = open(lock_dir / f'{domain}.lock', 'w')  # noqa: SIM115 (held for the session)
        try:
            fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            handle.close()
            continue
        _HELD_LOCKS.append(handle)
        return domain
    raise RuntimeError('no free ROS_DOMAIN_ID in 40..100 for this test session')


if 'FCW_ROS_TEST_DOMAIN_ID' not in os.environ or 'PYTEST_XDIST_WORKER' in os.environ:
    os.environ['FCW_ROS_TEST_DOMAIN_ID'] = str(_claim_domain_id())
os.environ['ROS_DOMAIN_ID'] = os.environ['FCW_ROS_TEST_DOMAIN_ID']
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('MPLBACKEND', 'Agg')


#: The test files that take longest (each a minute or more of one core in a whole run, from
#: ``pytest test --durations``), longest first. ``make test`` hands whole files to its xdist
#: workers in collection order (``--dist loadfile --no-loadscope-reorder``): these go first, so
#: that no worker starts one of them when the others are nearly done. The order changes no
#: result; a stale list only costs wall time.
LONGEST_FIRST = (
    'engines/test_stream_prediction_keys.py',
    'platform/test_colcon.py',
    'report/test_benefit.py',
    'engines/test_stream_models.py',
    'report/test_report.py',
    'io/test_parquet_results.py',
    'engines/test_stream.py',
    'engines/test_stream_external.py',
    'engines/test_dask.py',
    'data/test_data_crash_population.py',
)


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Under pytest-xdist, the files of :data:`LONGEST_FIRST` first (in that order), the
    others after them in their usual order."""
    if not hasattr(config, 'workerinput'):   # not an xdist worker: the usual order
        return
    test_dir = Path(__file__).parent
    rank = {name: number for number, name in enumerate(LONGEST_FIRST)}

    def place(item: pytest.Item) -> int:
        try:
            name = item.path.relative_to(test_dir).as_posix()
        except ValueError:
            return len(rank)
        return rank.get(name, len(rank))

    items.sort(key=place)   # stable: each file's tests, and the rest, keep their order


def _tmpfs(where: Path, options: str) -> Iterator[Path]:
    """A tmpfs mounted at ``where`` for one test (needs root; skipped otherwise)."""
    if os.geteuid() != 0:
        pytest.skip('mounting a tmpfs needs root')
    where.mkdir()
    done = subprocess.run(['mount', '-t', 'tmpfs', '-o', options, 'tmpfs', str(where)],
                          capture_output=True, text=True, check=False)
    if done.returncode != 0:
        pytest.skip(f'cannot mount a tmpfs here: {done.stderr.strip()}')
    try:
        yield where
    finally:
        subprocess.run(['umount', '-l', str(where)], capture_output=True, check=False)


@pytest.fixture
def small_disk(tmp_path: Path) -> Iterator[Path]:
    """An empty 64 KiB file system: writing more than that fails with ENOSPC."""
    yield from _tmpfs(tmp_path / 'small_disk', 'size=64k')


@pytest.fixture
def read_only_dir(tmp_path: Path) -> Iterator[Path]:
    """An empty directory on a read-only file system (root bypasses chmod, not this)."""
    yield from _tmpfs(tmp_path / 'read_only', 'ro,size=64k')
