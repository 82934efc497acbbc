# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The static checks of the repository: ruff (ruff.toml) and mypy (mypy.ini).

Each check runs the installed tool on the source tree, as CI does, and fails with the
tool's own report. A check is skipped only when its tool is not installed.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path
import subprocess
import sys

import pytest

ROOT = Path(__file__).resolve().parents[2]
RUFF_PATHS = ['fcw_ros', 'test', 'bench', 'tools', 'examples']
TIMEOUT_S = 300


def _run_tool(module: str, *args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess[str]:
    """Run ``python -m <module> <args>`` in ``cwd``, skipping the test if it is missing."""
    if importlib.util.find_spec(module) is None:
        pytest.skip(f'{module} is not installed in {sys.prefix} (pip install {module})')
    return subprocess.run([sys.executable, '-m', module, *args], cwd=cwd, capture_output=True,
                          text=True, timeout=TIMEOUT_S, check=False)


def _report(done: subprocess.CompletedProcess[str]) -> str:
    command = ' '.join(done.args[2:])
    return f'{command} exited with {done.returncode}:\n{done.stdout}{done.stderr}'


def _assert_clean(done: subprocess.CompletedProcess[str]) -> None:
    """Fail with the tool's report (not pytest's repr of it) unless the tool found nothing."""
    if done.returncode != 0:
        pytest.fail(_report(done), pytrace=False)


def test_ruff_finds_nothing() -> None:
    done = _run_tool('ruff', 'check', '--output-format', 'concise', *RUFF_PATHS)
    _assert_clean(done)


def test_mypy_on_the_whole_package_strict_on_the_core() -> None:
    """mypy.ini checks fcw_ros.core strictly wherever the run starts (its module sections
    go by module name; test_mypy_core_config_is_strict shows they are in force), so this
    one run of the package covers what a separate run of fcw_ros/core would."""
    done = _run_tool('mypy', 'fcw_ros')
    _assert_clean(done)


def test_ruff_config_enforces_the_layout(tmp_path: Path) -> None:
    """The configuration is in force: long lines, double quotes and unsorted imports fail."""
    sample = tmp_path / 'sample.py'
    sample.write_text(
        'from __future__ import annotations\n\n'
        'import sys\n'
        'import os\n\n'
        'NAME = "double quoted"\n'
        f"LONG = '{'x' * 100}'\n"
        'print(os.sep, sys.argv)\n')
    done = _run_tool('ruff', 'check', '--no-cache', '--config', str(ROOT / 'ruff.toml'),
                     '--output-format', 'concise', str(sample), cwd=tmp_path)
    assert done.returncode == 1, _report(done)
    for code in ('I001', 'Q000', 'E501'):
        assert f' {code} ' in done.stdout, _report(done)


def test_mypy_core_config_is_strict(tmp_path: Path) -> None:
    """A core module without annotations fails, one elsewhere in the package does not."""
    package = tmp_path / 'fcw_ros'
    (package / 'core').mkdir(parents=True)
    (package / '__init__.py').write_text('')
    (package / 'core' / '__init__.py').write_text('')
    untyped = 'def speed(distance, time):\n    return distance / time\n'
    (package / 'core' / 'untyped.py').write_text(untyped)
    (package / 'other.py').write_text(untyped)
    done = _run_tool('mypy', '--config-file', str(ROOT / 'mypy.ini'), '--cache-dir',
                     str(tmp_path / 'mypy_cache'), 'fcw_ros', cwd=tmp_path)
    assert done.returncode == 1, _report(done)
    assert 'fcw_ros/core/untyped.py:1: error' in done.stdout, _report(done)
    assert 'fcw_ros/other.py' not in done.stdout, _report(done)
