# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The outcome of SPEC.md section 6: first contact of the counterfactual, and its speed."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from fcw_ros.core.case import Case
from fcw_ros.core.driver import BrakeCommand
from fcw_ros.core.errors import ParameterError
from fcw_ros.core.fcw import TIME_DECIMALS
from fcw_ros.core.geometry import boxes_intersect, circumradius, CONTACT_TOL_M
from fcw_ros.core.kinematics import braking_steps, CarPath, CyclistMotion

__all__ = ['AVOIDED', 'MITIGATED', 'NO_EFFECT', 'NO_SPEED_REDUCTION', 'NOT_EVALUATED', 'OUTCOMES',
           'STALLED', 'CaseKinematics', 'Outcome', 'evaluate_brake', 'evaluate_brakes',
           'no_effect']

AVOIDED = 'avoided'
MITIGATED = 'mitigated'
NO_EFFECT = 'no_effect'
OUTCOMES = (AVOIDED, MITIGATED, NO_EFFECT)
NO_SPEED_REDUCTION = 'no_speed_reduction'
NOT_EVALUATED = 'not_evaluated'
"""The outcome cell of a row that is no outcome: the combination was not evaluated (its
``reason`` says why, e.g. :data:`STALLED`). Not one of :data:`OUTCOMES`: no rate, mean or
risk counts such a row (:func:`fcw_ros.core.results.evaluated`)."""
STALLED = 'stalled'
"""The reason of a :data:`NOT_EVALUATED` row of the stream engine: a stage did not answer a
step in time (shared/SPEC-stream.md 3), so the closed loop of the combination never ended."""


@dataclass(frozen=True)
class Outcome:
    """What the warning changed in one case at one parameter combination.

    :param outcome: ``'avoided'``, ``'mitigated'`` or ``'no_effect'``
    :param reason: ``''`` for avoided and mitigated; for no_effect the driver's reason
        (``'not_detected'``, ``'brake_after_impact'``, ``'original_brake_earlier'``) or
        ``'no_speed_reduction'``
    :param impact_time_s: time of the crash that remains: the counterfactual first contact
        ``t_c`` when mitigated, ``0`` (the original crash) for no_effect, None when avoided
    :param impact_speed_mps: car speed at that crash (0 when avoided)
    :param original_impact_speed_mps: ``v_orig``, original car speed at ``t = 0``
    :param speed_reduction_mps: ``v_orig - impact_speed_mps``
    """

    outcome: str
    reason: str
    impact_time_s: float | None
    impact_speed_mps: float
    original_impact_speed_mps: float
    speed_reduction_mps: float


def no_effect(reason: str, original_impact_speed_mps: float) -> Outcome:
    """The original crash stands, for ``reason``.

    :param reason: why (see :class:`Outcome`)
    :param original_impact_speed_mps: ``v_orig``
    """
    v_orig = original_impact_speed_mps
    return Outcome(NO_EFFECT, reason, 0.0, v_orig, v_orig, 0.0)


@dataclass(frozen=True, eq=False)
class CaseKinematics:
    """Everything about one case that every brake onset shares (path, cyclist, box sizes)."""

    case: Case
    path: CarPath
    cyclist: CyclistMotion
    reach: float
    original_impact_speed_mps: float

    @classmethod
    def of(cls, case: Case) -> CaseKinematics:
        """The shared kinematics of ``case`` (build it once to evaluate many onsets)."""
        reach = circumradius(case.car.length, case.car.width) \
            + circumradius(case.cyclist.length, case.cyclist.width)
        return cls(case, CarPath.of(case), CyclistMotion.of(case), reach,
                   float(case.car.track.speed[-1]))

    def braking_outcomes(self, onsets: Sequence[float], decel_mps2: float, *,
                         jerk_mps3: float | None = None,
                         a0: Sequence[float] | None = None) -> list[Outcome]:
        """The outcome of braking at each onset (SPEC.md sections 5 and 6), in one pass.

        Boxes are tested at ``t_j = t_b + j dt`` while ``t_j < t_stop`` (so a car that has
        stopped cannot be hit); a cheap centre-distance test selects the steps where the boxes
        can touch, and only those get the separating-axis test. Each onset's result is the
        same whichever onsets are evaluated with it.

        :param onsets: brake onsets ``t_b`` (s), each < 0
        :param decel_mps2: deceleration ``a`` (m/s^2)
        :param jerk_mps3: None for the ideal brake, else the ramp's jerk (SPEC-models M5)
        :param a0: the ramp's initial deceleration per onset (default 0)
        """
        case = self.case
        v_orig = self.original_impact_speed_mps
        if len(onsets) == 0:
            return []
        steps = braking_steps(self.path, case.t, case.car.track.speed, onsets, decel_mps2,
                              jerk_mps3=jerk_mps3, a0=a0)
        car_x, car_y = self.path.position(steps.s)
        cyc_x, cyc_y = self.cyclist.position(steps.t)
        dx, dy = cyc_x - car_x, cyc_y - car_y
        # The margin keeps exactly touching boxes for the exact test.
        near = np.flatnonzero(dx * dx + dy * dy <= (self.reach * (1.0 + 1e-9)) ** 2)
        # yaws only where the boxes can touch (elementwise the same values as for all steps)
        car_yaw = self.path.yaw(steps.s[near])
        cyc_yaw = self.cyclist.yaw_at(steps.t[near])
        hit = boxes_intersect(car_x[near], car_y[near], np.cos(car_yaw),
                              np.sin(car_yaw), case.car.length, case.car.width,
                              cyc_x[near], cyc_y[near], np.cos(cyc_yaw),
                              np.sin(cyc_yaw), case.cyclist.length, case.cyclist.width,
                              tol=CONTACT_TOL_M)
        contact = near[hit]
        rows, first = np.unique(steps.row[contact], return_index=True)
        first_contact = dict(zip(rows.tolist(), contact[first].tolist(), strict=True))
        results = []
        for r in range(len(onsets)):
            flat = first_contact.get(r)
            if flat is None:
                results.append(Outcome(AVOIDED, '', None, 0.0, v_orig, v_orig))
                continue
            impact_speed = float(steps.speed[flat])
            if impact_speed < v_orig:
                results.append(Outcome(MITIGATED, '', round(float(steps.t[flat]), TIME_DECIMALS),
                                       impact_speed, v_orig, v_orig - impact_speed))
            else:
                results.append(no_effect(NO_SPEED_REDUCTION, v_orig))
        return results


def _onset(brake: BrakeCommand) -> float:
    """The onset of a command that applies, checked with its deceleration."""
    if brake.brake_time_s is None:
        raise ParameterError('brake_time_s', 'a brake command that applies needs an onset')
    if not brake.decel_mps2 > 0.0:
        raise ParameterError('decel_mps2', f'must be > 0, got {brake.decel_mps2}')
    return brake.brake_time_s


def evaluate_brake(case: Case, brake: BrakeCommand) -> Outcome:
    """The outcome of one brake command (SPEC.md section 6).

    :param case: the case
    :param brake: from :func:`fcw_ros.core.driver.brake_command`
    :raises ParameterError: on a command that applies but has no onset or a bad deceleration
    """
    v_orig = float(case.car.track.speed[-1])
    if not brake.applies:
        return no_effect(brake.reason, v_orig)
    return CaseKinematics.of(case).braking_outcomes([_onset(brake)], brake.decel_mps2)[0]


def evaluate_brakes(case: Case, brakes: Sequence[BrakeCommand], *,
                    kinematics: CaseKinematics | None = None) -> list[Outcome]:
    """The outcome of each of several brake commands of one case, in order.

    Equal, outcome for outcome, to ``[evaluate_brake(case, b) for b in brakes]``, but the
    shared kinematics of the case are built once and the counterfactual is computed once per
    distinct (deceleration, onset), all onsets of a deceleration in one pass.

    :param case: the case
    :param brakes: brake commands, e.g. one per reaction time and warning
    :param kinematics: ``CaseKinematics.of(case)`` if the caller has it already
    :raises ParameterError: on a command that applies but has no onset or a bad deceleration,
        or kinematics of another case
    """
    if kinematics is not None and kinematics.case is not case:
        raise ParameterError('kinematics', f'built for case {kinematics.case.case_id!r}, not '
                             f'for {case.case_id!r}')
    v_orig = float(case.car.track.speed[-1])
    outcomes: list[Outcome | None] = [None] * len(brakes)
    by_decel: dict[float, dict[float, list[int]]] = {}
    for i, brake in enumerate(brakes):
        if not brake.applies:
            outcomes[i] = no_effect(brake.reason, v_orig)
            continue
        by_decel.setdefault(brake.decel_mps2, {}).setdefault(_onset(brake), []).append(i)
    if by_decel:
        shared = kinematics if kinematics is not None else CaseKinematics.of(case)
        for decel, by_onset in by_decel.items():
            onsets = sorted(by_onset)
            for onset, outcome in zip(onsets, shared.braking_outcomes(onsets, decel), strict=True):
                for i in by_onset[onset]:
                    outcomes[i] = outcome
    return outcomes  # type: ignore[return-value]
