# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Install fcw_ros into a prefix the way colcon's ament_python develop install does.

``setup.py develop`` links the source tree into the venv and, through setup.cfg's
``script_dir=$base/lib/fcw_ros``, writes every executable to ``<prefix>/lib/fcw_ros``;
``setup.py install_data`` installs the ament index marker, package.xml, config/ and bags/
under ``<prefix>/share``. Then the result is checked the way ``ros2 run`` resolves it.
"""

from __future__ import annotations

import argparse
import configparser
import os
from pathlib import Path
import subprocess
import sys

ROOT = Path(__file__).resolve().parent.parent


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--prefix', type=Path, default=Path(sys.prefix))
    args = parser.parse_args()
    prefix = args.prefix.resolve()
    env = dict(os.environ, SETUPTOOLS_USE_DISTUTILS='local')
    steps = [
        [sys.executable, 'setup.py', '-q', 'develop', '--no-deps',
         f'--script-dir={prefix / "lib" / "fcw_ros"}'],
        [sys.executable, 'setup.py', '-q', 'install_data', f'--install-dir={prefix}', '--force'],
    ]
    for cmd in steps:
        done = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True)
        if done.returncode != 0:
            sys.stderr.write(done.stdout + done.stderr)
            sys.stderr.write(f'fcw_ros install: {" ".join(cmd[1:4])} failed\n')
            return 1
    entry_points = configparser.ConfigParser()
    entry_points.read(ROOT / 'fcw_ros.egg-info' / 'entry_points.txt')
    executables = list(entry_points['console_scripts']) if entry_points.has_section(
        'console_scripts') else []
    missing = [name for name in executables if not (prefix / 'lib' / 'fcw_ros' / name).is_file()]
    marker = prefix / 'share' / 'ament_index' / 'resource_index' / 'packages' / 'fcw_ros'
    if missing or not marker.is_file() or not executables:
        sys.stderr.write(f'fcw_ros install: incomplete (missing executables {missing}, '
                         f'ament marker present: {marker.is_file()})\n')
        return 1
    print(f'fcw_ros installed in {prefix}: {len(executables)} executables in lib/fcw_ros')
    return 0


if __name__ == '__main__':
    sys.exit(main())
