# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""``evaluate_brakes``: many brake commands of one case at once, equal to ``evaluate_brake``."""

from __future__ import annotations

import random

import pytest

from fcw_ros.core.driver import brake_command, BrakeCommand
from fcw_ros.core.errors import ParameterError
from fcw_ros.core.fcw import warn
from fcw_ros.core.outcome import CaseKinematics, evaluate_brake, evaluate_brakes
from fcw_ros.core.params import DEFAULT_DECEL_MPS2, PAPER_GRID, SensorParams
from fcw_ros.core.sensor import detect
from fcw_ros.core.testing import generate_cases

CASES = generate_cases(24, seed=5)


def _commands(case, decels=(DEFAULT_DECEL_MPS2, 4.0)) -> list[BrakeCommand]:
    """The paper grid, plus a 5 deg FOV that misses cyclists, at two decelerations, through
    the stage functions."""
    commands = []
    for fov in (5.0, *PAPER_GRID.fovs_deg):
        detected = detect(case, SensorParams(fov)).detected
        for trigger in PAPER_GRID.triggers_s:
            warning = warn(case.t, detected, trigger)
            for reaction in PAPER_GRID.reactions_s:
                for decel in decels:
                    commands.append(brake_command(case, warning, reaction, decel))
    return commands


@pytest.mark.parametrize('case', CASES, ids=lambda c: c.case_id)
def test_equal_to_one_command_at_a_time(case) -> None:
    commands = _commands(case)
    expected = [evaluate_brake(case, command) for command in commands]
    assert evaluate_brakes(case, commands) == expected
    assert evaluate_brakes(case, commands, kinematics=CaseKinematics.of(case)) == expected
    # any order, repeats and a subset give each command its own outcome
    order = list(range(len(commands)))
    random.Random(case.case_id).shuffle(order)
    picked = order[:7] + order[:3]
    assert evaluate_brakes(case, [commands[i] for i in picked]) == [expected[i] for i in picked]


def test_the_sample_covers_every_kind_of_command() -> None:
    reasons = {c.reason for case in CASES for c in _commands(case)}
    outcomes = {o.outcome for case in CASES for o in evaluate_brakes(case, _commands(case))}
    assert {'', 'not_detected', 'brake_after_impact', 'original_brake_earlier'} <= reasons
    assert {'avoided', 'mitigated', 'no_effect'} <= outcomes


def test_no_command_and_only_commands_without_effect() -> None:
    case = CASES[0]
    assert evaluate_brakes(case, []) == []
    idle = BrakeCommand(0.9, None, DEFAULT_DECEL_MPS2, 'not_detected')
    outcome = evaluate_brakes(case, [idle])[0]
    assert outcome == evaluate_brake(case, idle)
    assert (outcome.outcome, outcome.reason) == ('no_effect', 'not_detected')


def test_bad_commands_and_foreign_kinematics_are_refused() -> None:
    case, other = CASES[0], CASES[1]
    with pytest.raises(ParameterError, match='brake_time_s'):
        evaluate_brakes(case, [BrakeCommand(0.9, None, DEFAULT_DECEL_MPS2, '')])
    with pytest.raises(ParameterError, match='decel_mps2'):
        evaluate_brakes(case, [BrakeCommand(0.9, -1.5, 0.0, '')])
    with pytest.raises(ParameterError, match='kinematics'):
        evaluate_brakes(case, [BrakeCommand(0.9, -1.5, DEFAULT_DECEL_MPS2, '')],
                        kinematics=CaseKinematics.of(other))
