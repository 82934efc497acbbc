# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""``python -m fcw_ros.core --cases FILE --out DIR [...]``: see :mod:`fcw_ros.core.cli`."""

from __future__ import annotations

import sys

from fcw_ros.core.cli import main

if __name__ == '__main__':
    sys.exit(main())
