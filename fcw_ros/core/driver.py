# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The warned driver of SPEC.md section 4: brake onset and when it has no effect."""

from __future__ import annotations

from dataclasses import dataclass

from fcw_ros.core.case import Case
from fcw_ros.core.fcw import TIME_DECIMALS, Warning
from fcw_ros.core.params import check_decel, check_reaction

__all__ = ['BrakeCommand', 'brake_command', 'brake_command_unchecked', 'NO_EFFECT_REASONS']

NOT_DETECTED = 'not_detected'
BRAKE_AFTER_IMPACT = 'brake_after_impact'
ORIGINAL_BRAKE_EARLIER = 'original_brake_earlier'
NO_EFFECT_REASONS = (NOT_DETECTED, BRAKE_AFTER_IMPACT, ORIGINAL_BRAKE_EARLIER)


@dataclass(frozen=True)
class BrakeCommand:
    """What the warned driver does.

    :param reaction_s: reaction time DR (s)
    :param brake_time_s: brake onset ``t_w + DR`` (s) whenever there is a warning (even
        if it has no effect), else None
    :param decel_mps2: deceleration (m/s^2)
    :param reason: ``''`` if the counterfactual braking applies, else ``'not_detected'``,
        ``'brake_after_impact'`` or ``'original_brake_earlier'``
    """

    reaction_s: float
    brake_time_s: float | None
    decel_mps2: float
    reason: str

    @property
    def applies(self) -> bool:
        """Whether the counterfactual braking replaces the original kinematics."""
        return self.reason == ''


def brake_command(case: Case, warning: Warning, reaction_s: float,
                  decel_mps2: float) -> BrakeCommand:
    """Brake onset ``t_b = t_w + DR`` and whether it changes anything (SPEC 4).

    The checks run in the order of SPEC 4: no warning, then ``t_b >= 0``, then an
    original brake at or before ``t_b``.

    :param case: the case (for its original brake time)
    :param warning: the FCW warning
    :param reaction_s: reaction time DR (s), >= 0
    :param decel_mps2: deceleration (m/s^2), > 0
    :raises ParameterError: on a bad reaction time or deceleration
    """
    return brake_command_unchecked(case.original_brake_time, warning, check_reaction(reaction_s),
                                   check_decel(decel_mps2))


def brake_command_unchecked(original_brake_time: float | None, warning: Warning,
                            reaction_s: float, decel_mps2: float) -> BrakeCommand:
    """:func:`brake_command` for parameters already validated (floats), e.g. of a grid.

    :param original_brake_time: the case's original brake time (s) or None
    :param warning: the FCW warning
    :param reaction_s: reaction time DR (s), a valid float
    :param decel_mps2: deceleration (m/s^2), a valid float
    """
    if warning.warning_time_s is None:
        return BrakeCommand(reaction_s, None, decel_mps2, NOT_DETECTED)
    brake_time = round(warning.warning_time_s + reaction_s, TIME_DECIMALS)
    if brake_time >= 0.0:
        reason = BRAKE_AFTER_IMPACT
    elif original_brake_time is not None and original_brake_time <= brake_time:
        reason = ORIGINAL_BRAKE_EARLIER
    else:
        reason = ''
    return BrakeCommand(reaction_s, brake_time, decel_mps2, reason)
