# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The simulation core of fcw_ros: the method of SPEC.md in numpy and shapely, no ROS.

Stages (SPEC sections 2 to 6), each usable on its own: :func:`detect` (sensor),
:func:`warn` (FCW), :func:`brake_command` (driver), :func:`evaluate_brake`
(counterfactual kinematics and outcome). :func:`evaluate_case` runs a whole
:class:`ParamGrid` on one case sharing work between combinations, and
:func:`run_sweep` runs many cases, optionally in several processes.
"""

from __future__ import annotations

from fcw_ros.core.case import (
    Agent,
    build_case,
    Case,
    case_from_dict,
    DT,
    G,
    grid,
    interp_yaw,
    Occluder,
    resample,
    SCENARIOS,
    Track,
)
from fcw_ros.core.driver import brake_command, BrakeCommand
from fcw_ros.core.errors import CaseError, FcwError, FormatError, ParameterError
from fcw_ros.core.evaluate import (
    evaluate_case,
    evaluate_case_by_stages,
    OUTCOME_COLUMNS,
    OutcomeRecord,
    run_sweep,
)
from fcw_ros.core.fcw import warn, Warning
from fcw_ros.core.kinematics import (
    car_pose_at_arclength,
    car_state,
    CarPath,
    Counterfactual,
    counterfactual,
    cyclist_pose,
)
from fcw_ros.core.outcome import evaluate_brake, evaluate_brakes, Outcome
from fcw_ros.core.params import (
    DEFAULT_DECEL_MPS2,
    PAPER_GRID,
    ParamGrid,
    SensorParams,
    VISIBILITIES,
)
from fcw_ros.core.sensor import detect, detect_many, Detections

__all__ = [
    'Agent', 'BrakeCommand', 'Case', 'CaseError', 'CarPath', 'Counterfactual',
    'DEFAULT_DECEL_MPS2', 'DT', 'Detections', 'FcwError', 'FormatError', 'G',
    'OUTCOME_COLUMNS', 'Occluder', 'Outcome', 'OutcomeRecord', 'PAPER_GRID', 'ParamGrid',
    'ParameterError', 'SCENARIOS', 'SensorParams', 'Track', 'VISIBILITIES', 'Warning',
    'brake_command', 'build_case', 'car_pose_at_arclength', 'car_state', 'case_from_dict',
    'counterfactual', 'cyclist_pose', 'detect', 'detect_many', 'evaluate_brake', 'evaluate_brakes',
    'evaluate_case', 'evaluate_case_by_stages', 'grid', 'interp_yaw', 'resample', 'run_sweep',
    'warn',
]
