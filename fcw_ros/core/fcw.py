# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The forward collision warning of SPEC.md section 3."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from fcw_ros.core.case import DT
from fcw_ros.core.params import check_trigger

__all__ = ['Warning', 'warn', 'warn_many', 'TIME_DECIMALS']

#: Times derived from the grid are rounded to 1 ns, so that -1.7 + 0.6 reads -1.1.
TIME_DECIMALS = 9


@dataclass(frozen=True)
class Warning:  # the domain name (shadows the builtin); import it as fcw.Warning
    """The warning of one detection series at one trigger TTC.

    :param trigger_ttc_s: the trigger TTC T (s); the theoretical warning is at t = -T
    :param warning_time_s: time of the warning (s), None if there is none
    :param delay_s: ``warning_time_s + T`` (s), None if there is no warning
    """

    trigger_ttc_s: float
    warning_time_s: float | None
    delay_s: float | None

    @property
    def issued(self) -> bool:
        """Whether a warning was issued before the impact."""
        return self.warning_time_s is not None


def warn(t: ArrayLike, detected: ArrayLike, trigger_ttc_s: float) -> Warning:
    """The first detected sample ``t_w`` with ``-T <= t_w < 0`` (SPEC 3).

    Both bounds are taken with a tolerance of dt/2, so the sample nearest to ``-T``
    counts and ``t = 0`` never does. A track that starts after ``-T`` is searched from
    its first sample (the delay is then positive even if that sample is detected).

    :param t: the case's time grid (s), ending at 0
    :param detected: detection flags, one per sample
    :param trigger_ttc_s: trigger TTC T (s), > 0
    :raises ParameterError: if T is not a positive number
    """
    trigger = check_trigger(trigger_ttc_s)
    times = np.asarray(t, dtype=np.float64)
    flags = np.asarray(detected, dtype=np.bool_)
    window = flags & (times >= -trigger - 0.5 * DT) & (times < -0.5 * DT)
    first = int(np.argmax(window))
    if not window[first]:
        return Warning(trigger, None, None)
    warning_time = round(float(times[first]), TIME_DECIMALS)
    return Warning(trigger, warning_time, round(warning_time + trigger, TIME_DECIMALS))


def warn_many(t: ArrayLike, detected: ArrayLike, triggers_s: Sequence[float]) -> list[Warning]:
    """:func:`warn` for several trigger TTCs of one detection series, in one pass.

    Equal, value for value, to ``[warn(t, detected, T) for T in triggers_s]``: the
    detected samples before ``t = 0`` are listed once and each trigger picks the first
    of them at or after its own trigger sample.

    :param t: the case's time grid (s), increasing, ending at 0
    :param detected: detection flags, one per sample
    :param triggers_s: trigger TTCs (s), each > 0
    :raises ParameterError: if a trigger is not a positive number
    """
    times = np.asarray(t, dtype=np.float64)
    flags = np.asarray(detected, dtype=np.bool_)
    seen = np.flatnonzero(flags & (times < -0.5 * DT))
    out = []
    for value in triggers_s:
        trigger = check_trigger(value)
        start = int(np.searchsorted(times, -trigger - 0.5 * DT, side='left'))
        pos = int(np.searchsorted(seen, start, side='left'))
        if pos == seen.shape[0]:
            out.append(Warning(trigger, None, None))
            continue
        warning_time = round(float(times[seen[pos]]), TIME_DECIMALS)
        out.append(Warning(trigger, warning_time, round(warning_time + trigger, TIME_DECIMALS)))
    return out
