# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Plausibility WARNINGS on loaded cases: boxes and speeds a cyclist or a car cannot have.

These are warnings, not errors: the case still runs (a reconstruction may hold a cargo
bike, a limousine or a downhill sprint), but a 3.9 m x 1.6 m box at 19.5 m/s labelled
"cyclist" is most likely a car put in the wrong column, and the user is told so. The hard
bounds that make a case invalid (absurd sizes and spans) are errors of the case model
(:mod:`fcw_ros.core.case`), not of this module.

Warnings are collected by :func:`collecting` (a context manager, used by
:func:`fcw_ros.io.read.read_cases`) from :func:`note`, which importers call too (e.g. for
a signed speed slightly below zero that they clip, :func:`clip_small_negative`).

Thresholds (docs/import.md repeats them); outside the range, a warning:

- cyclist length 1.0 - 3.0 m, assumed: a child's bicycle is about 1 m long, a tandem or a
  long cargo bike 2.5 - 3 m (the default box is the Euro NCAP bicyclist target, 1.9 m);
- cyclist width 0.3 - 1.2 m, assumed: handlebars of 0.4 - 0.8 m, a three-wheeled cargo
  bike about 1 m;
- cyclist speed up to 15 m/s (54 km/h), assumed: above what a fit rider holds on flat
  ground (about 50 km/h for short periods); faster only downhill or on a track;
- pedestrian (``vru.type`` ``pedestrian``; the limits of the road user follow its type)
  length 0.2 - 1.2 m and width 0.2 - 1.2 m, assumed: the body seen from above, a child to
  an adult with a bag (default box: 0.6 m x 0.5 m; the Euro NCAP child target,
  ``NCAP_Child`` of vectorgrp/OSC-NCAP-scenarios, is 0.298 m wide); speed up to 12.5 m/s,
  assumed: above the top speed of human sprinters (about 12 m/s);
- powered two-wheeler (``ptw``) length 1.5 - 3.0 m, width 0.5 - 1.3 m, assumed: scooters
  to large touring motorcycles; speed up to 70 m/s, assumed as for a car;
- car length 2.3 - 6.5 m, assumed: from the shortest city cars (about 2.5 m) to long
  pick-ups and vans (about 6 m);
- car width 1.3 - 2.55 m: the upper bound is the maximum width of road vehicles in the
  EU (Council Directive 96/53/EC, Annex I, 1.2), the lower bound is assumed;
- car speed up to 70 m/s (252 km/h), assumed: above the top speed of ordinary cars;
- a speed in [-0.05, 0) m/s is clipped to 0 (one warning per track), assumed: the noise of
  the signed speed of a road user standing still; below -0.05 m/s it is an error.
"""

from __future__ import annotations

from collections.abc import Iterator
import contextlib
import contextvars
from dataclasses import dataclass
import warnings as _warnings

import numpy as np
from numpy.typing import NDArray

from fcw_ros.core.case import Case

__all__ = ['LIMITS', 'LoadWarning', 'NEGATIVE_SPEED_TOL_MPS', 'PlausibilityWarning',
           'case_warnings', 'clip_small_negative', 'collecting', 'note', 'surely_plausible']

NEGATIVE_SPEED_TOL_MPS = 0.05

# road user -> (length range, width range, maximum speed); see the module docstring
LIMITS: dict[str, tuple[tuple[float, float], tuple[float, float], float]] = {
    'cyclist': ((1.0, 3.0), (0.3, 1.2), 15.0),
    'pedestrian': ((0.2, 1.2), (0.2, 1.2), 12.5),
    'ptw': ((1.5, 3.0), (0.5, 1.3), 70.0),
    'car': ((2.3, 6.5), (1.3, 2.55), 70.0),
}
_LABELS = {'cyclist': 'a cyclist', 'pedestrian': 'a pedestrian',
           'ptw': 'a powered two-wheeler', 'car': 'a car'}


class PlausibilityWarning(UserWarning):
    """Issued through :mod:`warnings` when no :func:`collecting` block is active."""


@dataclass(frozen=True)
class LoadWarning:
    """Something odd about a case that does not stop it from running.

    :param case_id: the case ('' for a line of no case, e.g. a repeated header)
    :param field: dotted field (e.g. ``cyclist.length``; '' for none)
    :param message: what is odd
    :param source: the file it came from, '' if unknown
    """

    case_id: str
    field: str
    message: str
    source: str = ''

    def __str__(self) -> str:
        where = f'{self.source}: ' if self.source else ''
        case = f'case {self.case_id!r}: ' if self.case_id else ''
        what = f'field {self.field!r}: ' if self.field else ''
        return f'{where}warning: {case}{what}{self.message}'


_SINK: contextvars.ContextVar[list[LoadWarning] | None] = contextvars.ContextVar(
    'fcw_ros_load_warnings', default=None)


@contextlib.contextmanager
def collecting() -> Iterator[list[LoadWarning]]:
    """Collect the :func:`note` calls made inside the block into the yielded list."""
    sink: list[LoadWarning] = []
    token = _SINK.set(sink)
    try:
        yield sink
    finally:
        _SINK.reset(token)


def note(warning: LoadWarning) -> None:
    """Record a warning in the active :func:`collecting` block (else :func:`warnings.warn`)."""
    sink = _SINK.get()
    if sink is None:
        _warnings.warn(str(warning), PlausibilityWarning, stacklevel=2)
    else:
        sink.append(warning)


def clip_small_negative(speed: NDArray[np.float64], *, case_id: str, field: str,
                        source: str = '') -> NDArray[np.float64]:
    """Speeds in ``[-NEGATIVE_SPEED_TOL_MPS, 0)`` set to 0, with one warning per track.

    Speeds below the tolerance are left as they are (the caller's check reports them).

    :param speed: the track's speeds (m/s)
    :param case_id: the case, for the warning
    :param field: the field, e.g. ``car.track.speed``
    :param source: the file, for the warning
    :returns: the speeds, a copy if anything was clipped
    """
    small = (speed < 0.0) & (speed >= -NEGATIVE_SPEED_TOL_MPS)
    if not small.any():
        return speed
    rows = np.flatnonzero(small)
    note(LoadWarning(case_id, field,
                     f'{rows.size} sample(s) slightly below zero (min {speed[rows].min():g} '
                     f'm/s, >= -{NEGATIVE_SPEED_TOL_MPS:g}) clipped to 0; first at sample '
                     f'{int(rows[0])}', source))
    out = speed.copy()
    out[small] = 0.0
    return out


def _range_message(name: str, value: float, low: float, high: float, unit: str) -> str | None:
    if low <= value <= high:
        return None
    return f'{name} {value:g} {unit} is outside {low:g} - {high:g} {unit}'


def surely_plausible(case: Case) -> bool:
    """True when :func:`case_warnings` of the case is empty, for sure: every box size and
    top speed within the limits of its kind (the usual case, decided with fewer steps)."""
    vru = str(getattr(case, 'vru_type', 'cyclist'))
    for kind, agent in ((vru if vru in LIMITS else 'cyclist', case.cyclist), ('car', case.car)):
        (l_low, l_high), (w_low, w_high), v_max = LIMITS[kind]
        if not (l_low <= agent.length <= l_high and w_low <= agent.width <= w_high
                and float(agent.track.speed.max()) <= v_max):
            return False
    return True


def case_warnings(case: Case, *, source: str = '') -> list[LoadWarning]:
    """The plausibility warnings of one case (see the module docstring for the limits).

    The road user (the ``cyclist`` agent) is held to the limits of its type
    (``Case.vru_type``: cyclist, pedestrian, ptw). One whose box would fit a car says so.

    :param case: a validated case
    :param source: the file, for the warnings
    """
    out: list[LoadWarning] = []
    vru = str(getattr(case, 'vru_type', 'cyclist'))
    for role, agent in (('cyclist', case.cyclist), ('car', case.car)):
        kind = vru if role == 'cyclist' and vru in LIMITS else role
        (l_low, l_high), (w_low, w_high), v_max = LIMITS[kind]
        label = _LABELS[kind]
        odd = []
        for key, value, low, high in (('length', agent.length, l_low, l_high),
                                      ('width', agent.width, w_low, w_high)):
            message = _range_message(f'{kind} box {key}', value, low, high, 'm')
            if message:
                odd.append(key)
                out.append(LoadWarning(case.case_id, f'{role}.{key}',
                                       f'{message}, implausible for {label} (warning only)',
                                       source))
        v_top = float(np.max(agent.track.speed))
        if v_top > v_max:
            odd.append('speed')
            out.append(LoadWarning(case.case_id, f'{role}.track.speed',
                                   f'{kind} speed up to {v_top:g} m/s ({v_top * 3.6:.0f} km/h) '
                                   f'is above {v_max:g} m/s, implausible for {label} '
                                   '(warning only)', source))
        if role == 'cyclist' and odd:
            (cl_low, cl_high), (cw_low, cw_high), _ = LIMITS['car']
            if cl_low <= agent.length <= cl_high and cw_low <= agent.width <= cw_high:
                out.append(LoadWarning(case.case_id, 'cyclist',
                                       f'the {kind} box {agent.length:g} m x {agent.width:g} m '
                                       'is the size of a car: are the participants swapped or '
                                       'mislabelled?', source))
    return out
