# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""fcw_ros: Forward Collision Warning effectiveness on car-to-cyclist crashes, in ROS 2."""

__version__ = '0.1.0'
