# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The evaluation of one case under a :class:`~fcw_ros.core.models.keys.ModelConfig`.

Stage functions, each callable on its own (by a node, per message):

- :func:`decision_window`, :func:`sensor_series`: the detection series of one sensor setting
  at several FOVs (M1: visibility model, ``confirm_frames``), computed where decisions can
  fall;
- :func:`ttc_series`: the TTC the FCW and AEB decide on (M2, M9), None for ``ideal``;
- :func:`decide`: the FCW decisions at several triggers, :func:`decide_aeb`: the AEB's
  (M1 latency, M2, M3; M10 with ``aeb.trigger btn:X``), as :class:`Decision`;
- :func:`brake_rows`: the rows of one (FOV, trigger) combination: the brake onset of each
  reaction bin (M3, M4), SPEC 4 and M5 rules, the counterfactual outcome per distinct onset
  (shared through :class:`CaseWork`), aggregated per outcome, reason and brake source.

:func:`evaluate_config` composes them over a grid for one case; the work that does not
depend on a key is shared through :class:`CaseWork` (detections once per sensor setting,
decisions once per TTC / trigger, the counterfactual once per distinct onset and brake
setting).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
import math

import numpy as np
from numpy.typing import NDArray

from fcw_ros.core.case import Case, DT, G
from fcw_ros.core.driver import (
    BRAKE_AFTER_IMPACT,
    brake_onsets,
    BRAKE_SOURCES as _SOURCES,
    driver_onset,
    NO_THREAT_PREDICTED,
    NOT_DETECTED,
    Onsets,
    ORIGINAL_BRAKE_EARLIER,
    ORIGINAL_BRAKE_STRONGER,
    REASON_CODES as _REASON_CODE,
    REASONS as _REASONS,
    WARNING_AFTER_IMPACT,
)
from fcw_ros.core.fcw import TIME_DECIMALS
from fcw_ros.core.models import stages
from fcw_ros.core.models.keys import ModelConfig, PAPER
from fcw_ros.core.models.looming import draw_noise
from fcw_ros.core.models.reaction import MonteCarlo
from fcw_ros.core.models.threat import brake_threat_number, BTN_TOLERANCE
from fcw_ros.core.outcome import AVOIDED, CaseKinematics, MITIGATED, NO_EFFECT, Outcome
from fcw_ros.core.sensor import confirmed, detect_many, detected_in_window, Detections

__all__ = ['BRAKE_AFTER_IMPACT', 'NOT_DETECTED', 'NO_THREAT_PREDICTED', 'ORIGINAL_BRAKE_EARLIER',
           'ORIGINAL_BRAKE_STRONGER', 'WARNING_AFTER_IMPACT', 'Bins', 'CaseWork', 'Decision',
           'OUTCOME_KINDS', 'REASONS', 'REASON_CODE', 'Row', 'bin_onsets', 'bin_rows',
           'brake_rows', 'decide', 'decide_aeb', 'decide_brake_threat', 'decides_at',
           'decision_window', 'effective_decel', 'evaluate_config', 'fcw_decisions',
           'fixed_onsets', 'merge_bins', 'onset_rule', 'prefetch_ttc', 'reaction_bins',
           'sensor_detections', 'sensor_series', 'ttc_horizon', 'ttc_limit', 'ttc_series']

BoolArray = NDArray[np.bool_]
FloatArray = NDArray[np.float64]

_HALF = 0.5 * DT
_PER_SECOND = round(1.0 / DT)
#: Up to this many distinct onsets a combination's counterfactuals are computed one by one
#: rather than as the grid table of every onset from the earliest to 0 (same values).
_FEW_ONSETS = 8


def _round(value: float) -> float:
    return round(value, TIME_DECIMALS)


@dataclass(frozen=True)
class Decision:
    """A decision of the FCW or the AEB.

    :param time_s: when it takes effect (the decision sample plus ``sensor.latency_s``),
        None when there is none before the impact
    :param reason: '' with a time, else ``not_detected``, ``no_threat_predicted`` or
        ``warning_after_impact``
    """

    time_s: float | None
    reason: str


@dataclass(frozen=True)
class Row:
    """One outcomes.csv row of a combination (before the case and grid columns)."""

    reaction_s: float
    outcome: str
    reason: str
    warning_time_s: float | None
    brake_time_s: float | None
    impact_speed_mps: float
    speed_reduction_mps: float
    probability: float
    brake_source: str


def effective_decel(case: Case, config: ModelConfig) -> float:
    """``a = min(brake.decel_mps2, mu g)`` (M5), ``brake.decel_mps2`` when the case has no mu."""
    decel = float(config.brake_decel_mps2)
    if case.mu is not None:
        return min(decel, float(case.mu) * G)
    return decel


def decision_window(case: Case, config: ModelConfig, triggers: Sequence[float]) -> BoolArray:
    """The samples whose detection flags a decision can look at.

    ``ideal`` TTC: ``[-T_max - dt/2, -dt/2)`` for the largest trigger (FCW, and the AEB's when
    it brakes), widened by ``confirm_frames - 1`` samples; a predicted TTC, or an AEB on the
    brake threat number (M10): every sample before 0.
    """
    t = case.t
    aeb = stages.SYSTEM.model(config.system).aeb
    if not stages.TTC.model(config.fcw_ttc).ideal or (
            aeb and stages.AEB_TRIGGER.model(config.aeb_trigger).brake_threat is not None):
        window: BoolArray = t < -_HALF
        return window
    largest = max(triggers) if triggers else 0.0
    if aeb:
        largest = max(largest, float(config.aeb_trigger_ttc_s))
    start = -largest - _HALF - (config.sensor_confirm_frames - 1) * DT
    out: BoolArray = (t >= start) & (t < -_HALF)
    return out


def sensor_series(case: Case, config: ModelConfig, fovs: Sequence[float],
                  window: BoolArray) -> list[BoolArray]:
    """The detected series per FOV (M1): visibility model, then ``confirm_frames``.

    Exact inside ``window`` (False outside it).
    """
    raw = detected_in_window(case, fovs, window, range_m=config.sensor_range_m,
                             mount_x=config.sensor_mount_x, mount_y=config.sensor_mount_y,
                             visibility=config.sensor_visibility)
    return [confirmed(series, config.sensor_confirm_frames) for series in raw]


def sensor_detections(case: Case, config: ModelConfig, fovs: Sequence[float]
                      ) -> list[Detections]:
    """The sensor stage over the whole track (what the sensor node publishes): every FOV's
    series (SPEC 2; M1 visibility), ``detected`` after ``sensor.confirm_frames`` (M1).
    :func:`sensor_series` is its ``detected`` inside a window, for the batch evaluation."""
    found = detect_many(case, fovs, range_m=config.sensor_range_m,
                        mount_x=config.sensor_mount_x, mount_y=config.sensor_mount_y,
                        visibility=config.sensor_visibility)
    frames = config.sensor_confirm_frames
    if frames <= 1:
        return found
    return [replace(det, detected=confirmed(det.detected, frames)) for det in found]


def ttc_horizon(config: ModelConfig) -> float | None:
    """The prediction horizon of the TTC model (K2): ``fcw.horizon_s``, except for
    ``estimated`` at the default horizon, which keeps M2's exact, unlimited TTC (None)."""
    horizon = float(config.fcw_horizon_s)
    if config.fcw_ttc == 'estimated' and horizon == PAPER.fcw_horizon_s:
        return None
    return horizon


def ttc_limit(config: ModelConfig, triggers: Sequence[float]) -> float | None:
    """The largest TTC a decision of ``config`` compares with: the largest FCW trigger
    (when the driver is warned) and the AEB's trigger TTC; None (every value) when the AEB
    decides on the brake threat number, which uses the TTC whatever its value (M10)."""
    system = stages.SYSTEM.model(config.system)
    limits = list(triggers) if system.driver else []
    if system.aeb:
        if stages.AEB_TRIGGER.model(config.aeb_trigger).brake_threat is not None:
            return None
        limits.append(float(config.aeb_trigger_ttc_s))
    return max(limits) + 1e-9 if limits else None


def ttc_series(case: Case, config: ModelConfig, limit_s: float | None = None
               ) -> FloatArray | None:
    """The TTC at every sample for a predicted ``fcw.ttc`` (M2, M9), None for ``ideal``.

    :param limit_s: values beyond it may be inf (:func:`ttc_limit`; the decisions are the
        same with or without it)
    """
    model = stages.TTC.model(config.fcw_ttc)
    return None if model.ideal else model.ttc(case, ttc_horizon(config), limit_s)


def prefetch_ttc(works: Sequence[CaseWork], configs: Sequence[ModelConfig],
                 triggers: Sequence[float]) -> None:
    """Fill the TTC cache of each case's work for ``configs`` with one call per TTC setting
    over all the cases (:meth:`~fcw_ros.core.models.stages.TtcModel.ttc_many`: the M9
    prediction of every sample of every case at once); the values are those
    :meth:`CaseWork.ttc_of` would compute for each case alone."""
    wanted: dict[tuple[str, float | None], float | None] = {}
    for config in configs:
        if stages.TTC.model(config.fcw_ttc).ideal:
            continue
        key = (config.fcw_ttc, ttc_horizon(config))
        limit = ttc_limit(config, triggers)
        if key in wanted:
            known = wanted[key]
            limit = None if known is None or limit is None else max(known, limit)
        wanted[key] = limit
    for (name, horizon), limit in wanted.items():
        series = stages.TTC.model(name).ttc_many([work.case for work in works], horizon, limit)
        for work, found in zip(works, series, strict=True):
            work.ttc[(name, horizon, limit)] = found


def _effect(index: int, t: FloatArray, latency: float) -> Decision:
    time = _round(float(t[index]) + latency) if latency else _round(float(t[index]))
    if time >= 0.0:
        return Decision(None, WARNING_AFTER_IMPACT)
    return Decision(time, '')


def decide(case: Case, config: ModelConfig, detected: BoolArray, triggers: Sequence[float],
           ttc: FloatArray | None) -> list[Decision]:
    """The FCW decision at each trigger TTC (SPEC 3, M1 latency, M2).

    ``ideal``: the first detected sample with ``-T - dt/2 <= t < -dt/2``; ``estimated``: the
    first detected sample ``t < -dt/2`` with ``TTC_est <= T + 1e-9``. Its effect is at
    ``t + sensor.latency_s``, none when that is not before 0.
    """
    t = case.t
    latency = float(config.sensor_latency_s)
    seen = np.flatnonzero(detected & (t < -_HALF))
    out = []
    for trigger in triggers:
        if ttc is None:
            start = int(np.searchsorted(t, -trigger - _HALF, side='left'))
            pos = int(np.searchsorted(seen, start, side='left'))
            out.append(Decision(None, NOT_DETECTED) if pos == seen.shape[0]
                       else _effect(int(seen[pos]), t, latency))
            continue
        threat = np.flatnonzero(ttc[seen] <= trigger + 1e-9)
        if threat.shape[0] == 0:
            out.append(Decision(None, NO_THREAT_PREDICTED if seen.shape[0] else NOT_DETECTED))
        else:
            out.append(_effect(int(seen[threat[0]]), t, latency))
    return out


def decide_brake_threat(case: Case, config: ModelConfig, detected: BoolArray,
                        ttc: FloatArray | None, threshold: float) -> Decision:
    """The AEB's trigger on the brake threat number (SPEC-models-2 M10), before its latency.

    The first detected sample ``t < -dt/2`` with ``BTN >= X - 1e-9``, ``BTN = v^2 / (2 d) /
    a_max``: d the car's arc length to the original contact (``ideal``) or the length of
    its predicted path up to the predicted contact (inf, BTN 0, where none is predicted),
    ``a_max`` = :func:`effective_decel`. Its effect is at ``t + sensor.latency_s`` as M1.
    None found: ``no_threat_predicted`` when the cyclist was detected before 0, else
    ``not_detected``.
    """
    t = case.t
    seen = np.flatnonzero(detected & (t < -_HALF))
    if seen.shape[0] == 0:
        return Decision(None, NOT_DETECTED)
    model = stages.TTC.model(config.fcw_ttc)
    tau = -t if ttc is None else ttc
    distance = model.path_length(case, tau)[seen]
    threat = brake_threat_number(case.car.track.speed[seen], distance,
                                 effective_decel(case, config))
    found = np.flatnonzero(threat >= threshold - BTN_TOLERANCE)
    if found.shape[0] == 0:
        return Decision(None, NO_THREAT_PREDICTED)
    return _effect(int(seen[found[0]]), t, float(config.sensor_latency_s))


def fcw_decisions(case: Case, config: ModelConfig, detected: BoolArray,
                  triggers: Sequence[float], ttc: FloatArray | None
                  ) -> tuple[list[Decision | None], Decision | None]:
    """The decision stage of one detection series (SPEC 3, M1 to M3, M10): the FCW's
    decision at each trigger (:func:`decide`; None each when ``system`` has no driver) and
    the AEB's brake onset (:func:`decide_aeb`; None without an AEB). The fcw node and the
    batch evaluation both call it.

    :param ttc: the TTC series the decisions use (:meth:`CaseWork.ttc_of`; None for ideal)
    """
    system = stages.SYSTEM.model(config.system)
    warnings: list[Decision | None] = (list(decide(case, config, detected, triggers, ttc))
                                       if system.driver else [None] * len(triggers))
    aeb = decide_aeb(case, config, detected, ttc) if system.aeb else None
    return warnings, aeb


def decide_aeb(case: Case, config: ModelConfig, detected: BoolArray,
               ttc: FloatArray | None) -> Decision:
    """The AEB's brake onset (M3): its trigger decision plus ``aeb.latency_s``.

    The trigger is M3's TTC threshold, or with ``aeb.trigger btn:X`` the brake threat number
    (:func:`decide_brake_threat`). The onset may be at or after 0 (then SPEC 4 makes it
    ``brake_after_impact``).
    """
    threshold = stages.AEB_TRIGGER.model(config.aeb_trigger).brake_threat
    if threshold is None:
        decision = decide(case, config, detected, [float(config.aeb_trigger_ttc_s)], ttc)[0]
    else:
        decision = decide_brake_threat(case, config, detected, ttc, threshold)
    if decision.time_s is None:
        return decision
    return Decision(_round(decision.time_s + float(config.aeb_latency_s)), '')


@dataclass
class CaseWork:
    """What every configuration of one case shares (built once per case)."""

    case: Case
    detections: dict[tuple[object, ...], list[BoolArray]] = field(default_factory=dict)
    ttc: dict[tuple[str, float | None, float | None], FloatArray | None] = field(
        default_factory=dict)
    outcomes: dict[tuple[object, ...], dict[tuple[float, float], Outcome]] = field(
        default_factory=dict)
    kinematics: CaseKinematics | None = None
    tables: dict[tuple[object, ...], _GridTable] = field(default_factory=dict)
    stimulus: dict[str, FloatArray] = field(default_factory=dict)
    noise: dict[tuple[int, int], FloatArray] = field(default_factory=dict)

    @property
    def v_orig(self) -> float:
        """Original impact speed."""
        return float(self.case.car.track.speed[-1])

    def series(self, config: ModelConfig, fovs: Sequence[float], window: BoolArray
               ) -> list[BoolArray]:
        """:func:`sensor_series`, once per sensor setting and window."""
        key = (config.sensor_range_m, config.sensor_mount_x, config.sensor_mount_y,
               config.sensor_visibility, config.sensor_confirm_frames, tuple(fovs),
               int(np.argmax(window)) if window.any() else -1, int(window.sum()))
        found = self.detections.get(key)
        if found is None:
            found = sensor_series(self.case, config, fovs, window)
            self.detections[key] = found
        return found

    def ttc_of(self, config: ModelConfig, limit_s: float | None = None
               ) -> FloatArray | None:
        """:func:`ttc_series`, once per TTC model and horizon: a series computed up to a larger
        limit (or none) serves a smaller one, the decisions being the same."""
        model = (config.fcw_ttc, ttc_horizon(config))
        for (name, horizon, limit), series in self.ttc.items():
            if (name, horizon) == model and (limit is None or (
                    limit_s is not None and limit >= limit_s)):
                return series
        found = ttc_series(self.case, config, limit_s)
        self.ttc[(*model, limit_s)] = found
        return found

    def braking(self, config: ModelConfig, decel: float, pairs: Sequence[tuple[float, float]]
                ) -> dict[tuple[float, float], Outcome]:
        """The counterfactual outcome of each (onset, a0), once per brake setting."""
        ramp = stages.BRAKE.model(config.brake_model).ramp
        key: tuple[object, ...] = (decel, float(config.brake_jerk_mps3) if ramp else None)
        cache = self.outcomes.setdefault(key, {})
        todo = sorted({p for p in pairs if p not in cache})
        if todo:
            if self.kinematics is None:
                self.kinematics = CaseKinematics.of(self.case)
            found = self.kinematics.braking_outcomes(
                [p[0] for p in todo], decel,
                jerk_mps3=float(config.brake_jerk_mps3) if ramp else None,
                a0=[p[1] for p in todo] if ramp else None)
            cache.update(zip(todo, found, strict=True))
        return cache

    def covers(self, config: ModelConfig, decel: float, onsets: FloatArray) -> bool:
        """Whether :meth:`on_grid` already holds the outcomes of these grid onsets."""
        ramp = stages.BRAKE.model(config.brake_model).ramp
        table = self.tables.get((decel, float(config.brake_jerk_mps3) if ramp else None))
        return table is not None and round(float(onsets.min()) * _PER_SECOND) >= table.low

    def on_grid(self, config: ModelConfig, decel: float, steps: NDArray[np.int64]
                ) -> tuple[NDArray[np.int64], NDArray[np.int64], FloatArray, FloatArray]:
        """Outcome codes (kind, reason) and speeds (impact, reduction) of braking from a0 = 0
        at the grid onsets ``steps / 100`` (all < 0), computed once per onset and brake
        setting: the first request computes every onset from the earliest asked to -dt in
        one pass (a reaction distribution asks for nearly all of them)."""
        ramp = stages.BRAKE.model(config.brake_model).ramp
        key: tuple[object, ...] = (decel, float(config.brake_jerk_mps3) if ramp else None)
        table = self.tables.get(key)
        low = int(steps.min())
        if table is None or low < table.low:
            high = -1 if table is None else table.low - 1
            new = np.arange(low, high + 1, dtype=np.int64)
            if self.kinematics is None:
                self.kinematics = CaseKinematics.of(self.case)
            found = self.kinematics.braking_outcomes(
                (new / _PER_SECOND).tolist(), decel,
                jerk_mps3=float(config.brake_jerk_mps3) if ramp else None)
            part = _GridTable(low, np.array([_KINDS.index(o.outcome) for o in found]),
                              np.array([_REASON_CODE[o.reason] for o in found]),
                              np.array([o.impact_speed_mps for o in found]),
                              np.array([o.speed_reduction_mps for o in found]))
            table = part if table is None else part.joined(table)
            self.tables[key] = table
        i = steps - table.low
        return table.kind[i], table.reason[i], table.speed[i], table.reduction[i]


@dataclass(frozen=True)
class _GridTable:
    """Outcomes of the grid onsets ``low, ..., -1`` (in steps of dt) of one brake setting."""

    low: int
    kind: NDArray[np.int64]
    reason: NDArray[np.int64]
    speed: FloatArray
    reduction: FloatArray

    def joined(self, later: _GridTable) -> _GridTable:
        """This table (earlier onsets) followed by ``later``."""
        return _GridTable(self.low, np.concatenate((self.kind, later.kind)),
                          np.concatenate((self.reason, later.reason)),
                          np.concatenate((self.speed, later.speed)),
                          np.concatenate((self.reduction, later.reduction)))


_KINDS = (AVOIDED, MITIGATED, NO_EFFECT)
OUTCOME_KINDS = _KINDS
"""Outcome codes of :func:`merge_bins` (index -> outcome)."""
REASONS = _REASONS
"""Reason codes of :func:`merge_bins` and :attr:`Bins.reason` (index -> reason)."""
REASON_CODE = _REASON_CODE
"""Reason -> code."""


def decides_at(t: float, detected: bool, ttc: float | None, trigger: float) -> bool:
    """The condition of :func:`decide` at one sample: whether the FCW (or the AEB, at its
    trigger) decides at a sample of time ``t`` (s, case time) with the detection flag
    ``detected`` and the TTC ``ttc`` (None for ``ideal``). :func:`decide` takes the first
    sample at which it holds (SPEC 3, M2); a stream node tests each step as it comes.

    >>> decides_at(-1.7, True, None, 1.7), decides_at(-1.8, True, None, 1.7)
    (True, False)
    >>> decides_at(-3.0, True, 1.6, 1.7), decides_at(-3.0, False, 1.6, 1.7)
    (True, False)
    """
    if not detected or not t < -_HALF:
        return False
    if ttc is None:
        return t >= -trigger - _HALF
    return ttc <= trigger + 1e-9


def onset_rule(work: CaseWork, config: ModelConfig, onset: float) -> tuple[str, float]:
    """SPEC 4 and M5 for one brake onset (:func:`~fcw_ros.core.driver.brake_onsets`, as
    :func:`bin_onsets` applies them to each bin): ``(reason, a0)``, reason '' when the
    counterfactual braking runs (from ``a0``).

    :param onset: the brake onset (s, case time)
    """
    found = brake_onsets(work.case, np.array([float(onset)]), None, NOT_DETECTED,
                         decel=effective_decel(work.case, config), assist=config.driver_assist,
                         ramp=stages.BRAKE.model(config.brake_model).ramp)
    return _REASONS[int(found.reason[0])], float(found.a0[0])


@dataclass(frozen=True)
class Bins:
    """The brake onsets of one combination's reaction bins (the driver part of
    :func:`brake_rows`): what the ``driver_model`` node publishes, entry per bin.

    :param reactions: reaction time of each bin (s)
    :param probabilities: its probability (sum 1; ``[1]`` for a fixed reaction)
    :param onsets: brake onset, NaN where nobody brakes
    :param from_aeb: True where the AEB brakes
    :param reason: the SPEC 4 / M5 reason code of each bin (0 where the counterfactual runs)
    :param a0: deceleration at the onset (M5 assist with a ramp; else 0)
    :param live: True where the counterfactual runs
    :param fixed: True for a fixed reaction time (one bin, not merged)
    """

    reactions: FloatArray
    probabilities: FloatArray
    onsets: FloatArray
    from_aeb: BoolArray
    reason: NDArray[np.int64]
    a0: FloatArray
    live: BoolArray
    fixed: bool

    @property
    def reasons(self) -> list[str]:
        """The reason texts ('' where the counterfactual runs)."""
        return [_REASONS[int(code)] for code in self.reason]

    @property
    def sources(self) -> list[str]:
        """Who brakes in each bin: ``driver``, ``aeb`` or '' (nobody)."""
        return [_SOURCES[int(code)] for code in self.source_codes]

    @property
    def source_codes(self) -> NDArray[np.int64]:
        """Codes of :attr:`sources`."""
        out: NDArray[np.int64] = np.where(~np.isnan(self.onsets),
                                          np.where(self.from_aeb, 2, 1), 0).astype(np.int64)
        return out

    @classmethod
    def of(cls, reactions: Sequence[float], probabilities: Sequence[float],
           onsets: Sequence[float | None], sources: Sequence[str], reasons: Sequence[str],
           a0: Sequence[float], live: Sequence[bool], *, fixed: bool) -> Bins:
        """The bins from their columns (as a ``BrakeCommands`` message carries them).

        :raises ValueError: on an unknown reason
        """
        return cls(np.array(reactions, dtype=np.float64),
                   np.array(probabilities, dtype=np.float64),
                   np.array([math.nan if o is None else o for o in onsets], dtype=np.float64),
                   np.array([s == 'aeb' for s in sources], dtype=np.bool_),
                   np.array([_REASON_CODE[r] for r in reasons], dtype=np.int64),
                   np.array(a0, dtype=np.float64), np.array(live, dtype=np.bool_), fixed)


def reaction_bins(work: CaseWork, config: ModelConfig, warning: Decision | None
                  ) -> tuple[NDArray[np.int64], FloatArray] | None:
    """The reaction bins ``(k, p)`` of one warning (reaction k dt with probability p), None
    for the grid's fixed reaction times.

    ``driver.model = looming:...`` (M11): the accumulator's onsets after this warning
    (:mod:`.looming`; its stimulus once per case, the Monte Carlo noise once per case and
    ``mc:N,SEED``); one bin ``k = 0`` where there is no warning (nobody reacts). Else the
    ``driver.reaction`` distribution's bins under ``driver.integration`` (M4), the same for
    every warning of the case.
    """
    case = work.case
    response = stages.DRIVER.model(config.driver_model)
    if response is None:
        reaction = stages.REACTION.model(config.driver_reaction)
        if reaction is None:
            return None
        return stages.INTEGRATION.model(config.driver_integration).bins(reaction, case.case_id)
    if warning is None or warning.time_s is None:
        return np.zeros(1, dtype=np.int64), np.ones(1)
    rate = work.stimulus.get(config.driver_model)
    if rate is None:
        rate = response.rate(case)
        work.stimulus[config.driver_model] = rate
    noise = None
    integration = stages.INTEGRATION.model(config.driver_integration)
    if response.noisy and isinstance(integration, MonteCarlo):
        key = (integration.n, integration.seed)
        noise = work.noise.get(key)
        if noise is None:
            noise = draw_noise(case.case_id, integration.n, integration.seed, case.n_samples)
            work.noise[key] = noise
    start = round((warning.time_s - float(case.t[0])) / DT)
    return response.bins(rate, start, noise)


def fixed_onsets(work: CaseWork, config: ModelConfig, warning_times: Sequence[float | None],
                 none_reasons: Sequence[str], aeb_times: Sequence[float | None],
                 reactions: Sequence[float]) -> Onsets:
    """The brake onsets of fixed reaction times (one bin each) of many entries at once: every
    entry (its FCW warning time, why nobody is warned, the AEB's onset; None: none) with
    every reaction, entry outer, reaction inner, by one
    :func:`~fcw_ros.core.driver.brake_onsets` (the driver's onset ``t_w + DR`` of
    :func:`~fcw_ros.core.driver.driver_onset`, SPEC 4, M3, M5). :func:`bin_onsets` (a fixed
    reaction), the driver_model node (all entries of a case) and :func:`_fixed_rows` use it.

    :param warning_times: per entry, the warning time (s) or None
    :param none_reasons: per entry, why nobody brakes without an onset ('': not_detected)
    :param aeb_times: per entry, the AEB onset (s) or None
    :param reactions: the fixed reaction times (s)
    """
    driver = [driver_onset(t_w, float(r)) for t_w in warning_times for r in reactions]
    per_entry = len(reactions)
    aeb = [math.nan if t is None else t for t in aeb_times for _ in range(per_entry)]
    reasons = [why for why in none_reasons for _ in range(per_entry)]
    return brake_onsets(work.case, np.array(driver, dtype=np.float64),
                        np.array(aeb, dtype=np.float64), reasons,
                        decel=effective_decel(work.case, config), assist=config.driver_assist,
                        ramp=stages.BRAKE.model(config.brake_model).ramp)


def bin_onsets(work: CaseWork, config: ModelConfig, warning: Decision | None,
               aeb: Decision | None, steps: NDArray[np.int64] | None,
               probabilities: FloatArray | None, reaction_s: float | None) -> Bins:
    """The brake onset of each reaction bin and the SPEC 4 / M5 rules (see
    :func:`brake_rows`, whose parameters these are; a fixed reaction by
    :func:`fixed_onsets`)."""
    none_reason = (warning.reason if warning is not None else
                   aeb.reason if aeb is not None else NOT_DETECTED)
    aeb_time = None if aeb is None else aeb.time_s
    if steps is None:
        reaction = float(reaction_s if reaction_s is not None else 0.0)
        found = fixed_onsets(work, config, [None if warning is None else warning.time_s],
                             [none_reason], [aeb_time], [reaction])
        return Bins(np.array([reaction]), np.ones(1), found.onsets, found.from_aeb,
                    found.reason, found.a0, found.live, True)
    assert probabilities is not None
    reactions = steps / _PER_SECOND
    driver = np.full(steps.shape[0], math.nan)
    if warning is not None and warning.time_s is not None:
        # on the grid, round(t_w + k dt, 9) is the float nearest to (j_w + k) / 100
        driver = (round(warning.time_s * _PER_SECOND) + steps) / _PER_SECOND
    found = brake_onsets(work.case, driver, aeb_time, none_reason,
                         decel=effective_decel(work.case, config), assist=config.driver_assist,
                         ramp=stages.BRAKE.model(config.brake_model).ramp)
    return Bins(reactions, probabilities, found.onsets, found.from_aeb, found.reason, found.a0,
                found.live, False)


def bin_rows(work: CaseWork, config: ModelConfig, decel: float, bins: Bins,
             warning_time: float | None) -> list[Row]:
    """The counterfactual of each live bin (shared through ``work``) and the rows of the
    combination: bins merged per (outcome, reason, brake source), see :func:`brake_rows`.

    :param decel: the effective deceleration (:func:`effective_decel`)
    :param warning_time: the FCW warning time of the combination (None: none)
    """
    v_orig = work.v_orig
    fixed = bins.fixed
    onsets, a0 = bins.onsets, bins.a0
    reason = bins.reason.copy()
    live = bins.live.copy()
    kind = np.full(onsets.shape[0], 2, dtype=np.int64)
    speed = np.full(onsets.shape[0], v_orig)
    reduction = np.zeros(onsets.shape[0])
    on_grid = live & (a0 == 0.0) if not fixed else np.zeros_like(live)
    grid_count = int(on_grid.sum())
    if grid_count and not work.covers(config, decel, onsets[on_grid]) and (
            grid_count <= _FEW_ONSETS or np.unique(onsets[on_grid]).shape[0] <= _FEW_ONSETS):
        # a few onsets (a deterministic looming driver): their own counterfactuals, not
        # the grid table from the earliest of them to 0 (each onset's outcome is the same
        # whichever onsets are evaluated with it, CaseKinematics.braking_outcomes)
        on_grid[:] = False
    if on_grid.any():
        j = np.rint(onsets[on_grid] * _PER_SECOND).astype(np.int64)
        kind[on_grid], reason[on_grid], speed[on_grid], reduction[on_grid] = work.on_grid(
            config, decel, j)
        live &= ~on_grid
    if live.any():
        if int(live.sum()) == 1:   # one bin (a fixed or a deterministic looming onset)
            pairs = [(float(onsets[live][0]), float(a0[live][0]))]
            inverse = np.zeros(1, dtype=np.int64)
        else:
            keys, inverse = np.unique(np.stack([onsets[live], a0[live]]), axis=1,
                                      return_inverse=True)
            pairs = [(float(o), float(a)) for o, a in zip(keys[0], keys[1], strict=True)]
        table = work.braking(config, decel, pairs)
        found = [table[pair] for pair in pairs]
        inverse = inverse.reshape(-1)
        kind[live] = np.array([_KINDS.index(o.outcome) for o in found])[inverse]
        reason[live] = np.array([_REASON_CODE[o.reason] for o in found])[inverse]
        speed[live] = np.array([o.impact_speed_mps for o in found])[inverse]
        reduction[live] = np.array([o.speed_reduction_mps for o in found])[inverse]
    return merge_bins(bins, kind, reason, speed, reduction, warning_time)


def merge_bins(bins: Bins, kind: NDArray[np.int64], reason: NDArray[np.int64],
               speed: FloatArray, reduction: FloatArray, warning_time: float | None
               ) -> list[Row]:
    """The rows of a combination from the outcome of each of its bins: merged per
    (outcome, reason, brake source), probability summed, the other values
    probability-weighted means (M4); one row for a fixed reaction.

    :param bins: the bins (:func:`bin_onsets`, or one closed-loop run each)
    :param kind: outcome code per bin (index into :data:`OUTCOME_KINDS`)
    :param reason: reason code per bin (index into :data:`REASONS`)
    :param speed: impact speed per bin
    :param reduction: speed reduction per bin
    :param warning_time: the FCW warning time of the combination (None: none)
    """
    fixed = bins.fixed
    onsets, probs, reactions = bins.onsets, bins.probabilities, bins.reactions
    has = ~np.isnan(onsets)
    source = bins.source_codes
    group = (kind * len(_REASONS) + reason) * len(_SOURCES) + source
    if fixed:
        i = 0
        return [Row(float(reactions[i]), _KINDS[kind[i]], _REASONS[reason[i]], warning_time,
                    float(onsets[i]) if has[i] else None, float(speed[i]),
                    float(reduction[i]), 1.0, _SOURCES[source[i]])]
    size = len(_KINDS) * len(_REASONS) * len(_SOURCES)
    total = np.bincount(group, weights=probs, minlength=size)
    codes = np.flatnonzero(np.bincount(group, minlength=size))
    first = np.array([int(np.argmax(group == g)) for g in codes.tolist()])
    mean_reaction = np.bincount(group, weights=probs * reactions, minlength=size)
    mean_speed = np.bincount(group, weights=probs * speed, minlength=size)
    mean_reduction = np.bincount(group, weights=probs * reduction, minlength=size)
    time_mass = np.bincount(group, weights=np.where(has, probs, 0.0), minlength=size)
    time_sum = np.bincount(group, weights=np.where(has, probs * onsets, 0.0), minlength=size)
    out = []
    for position in np.argsort(first, kind='stable').tolist():
        g = int(codes[position])
        i = int(first[position])
        mean_reaction[g] /= total[g]
        mean_speed[g] /= total[g]
        mean_reduction[g] /= total[g]
        brake = float(time_sum[g] / time_mass[g]) if time_mass[g] > 0.0 else None
        out.append(Row(float(mean_reaction[g]), _KINDS[kind[i]], _REASONS[reason[i]],
                       warning_time, brake, float(mean_speed[g]), float(mean_reduction[g]),
                       float(total[g]), _SOURCES[source[i]]))
    return out


def brake_rows(work: CaseWork, config: ModelConfig, warning: Decision | None,
               aeb: Decision | None, steps: NDArray[np.int64] | None,
               probabilities: FloatArray | None, reaction_s: float | None) -> list[Row]:
    """The rows of one combination (SPEC 4 to 6, M3 to M5).

    Each reaction bin (one for a fixed reaction) gets its brake onset: the driver's
    ``t_w + r`` and / or the AEB's, the earlier of the two (the driver on a tie); then SPEC
    4 (no onset, onset at or after 0, original brake at or before it; with
    ``driver.assist`` the last becomes the M5 test) and the counterfactual of each distinct
    onset. Bins are merged per (outcome, reason, brake source): probability summed, the
    other values probability-weighted means (M4). :func:`bin_onsets` then :func:`bin_rows`
    (the node graph runs the first in ``driver_model``, the second in the ``evaluator``).

    :param work: the case's shared work
    :param config: the configuration
    :param warning: the FCW decision (None when the system has no driver)
    :param aeb: the AEB onset (None when the system has no AEB)
    :param steps: reaction bins ``k`` (reaction ``k dt``) for a distribution, else None
    :param probabilities: their probabilities (sum 1)
    :param reaction_s: the fixed reaction time (when ``steps`` is None)
    """
    bins = bin_onsets(work, config, warning, aeb, steps, probabilities, reaction_s)
    return bin_rows(work, config, effective_decel(work.case, config), bins,
                    warning.time_s if warning is not None else None)


def _no_effect_outcome(reason: str, v_orig: float) -> Outcome:
    return Outcome(NO_EFFECT, reason, 0.0, v_orig, v_orig, 0.0)


def _fixed_rows(work: CaseWork, config: ModelConfig, fovs: Sequence[float],
                triggers: Sequence[float], reactions: Sequence[float],
                decisions: Sequence[tuple[Sequence[Decision | None], Decision | None]]
                ) -> list[tuple[float, float, Row]]:
    """The rows of fixed reaction times: one bin each (:func:`brake_rows`), the onsets of
    the whole configuration by one :func:`~fcw_ros.core.driver.brake_onsets` and every
    counterfactual in one pass."""
    decel = effective_decel(work.case, config)
    plan = []
    warning_times: list[float | None] = []
    aeb_times: list[float | None] = []
    none_reasons: list[str] = []
    for fov, (warnings, aeb) in zip(fovs, decisions, strict=True):
        aeb_time = None if aeb is None else aeb.time_s
        for trigger, warning in zip(triggers, warnings, strict=True):
            warning_time = warning.time_s if warning is not None else None
            warning_times.append(warning_time)
            none_reasons.append(warning.reason if warning is not None else
                                aeb.reason if aeb is not None else NOT_DETECTED)
            aeb_times.append(aeb_time)
            plan += [(fov, trigger, float(reaction), warning_time) for reaction in reactions]
    found = fixed_onsets(work, config, warning_times, none_reasons, aeb_times, reactions)
    onsets = found.onsets.tolist()
    a0s = found.a0.tolist()
    live = found.live.tolist()
    reasons = [_REASONS[code] for code in found.reason.tolist()]
    sources = [_SOURCES[code] for code in found.source_codes.tolist()]
    pairs = [(onsets[i], a0s[i]) for i in range(len(plan)) if live[i]]
    table = work.braking(config, decel, pairs) if pairs else {}
    v_orig = work.v_orig
    out = []
    for i, (fov, trigger, reaction, warning_time) in enumerate(plan):
        outcome = (table[(onsets[i], a0s[i])] if live[i]
                   else _no_effect_outcome(reasons[i], v_orig))
        onset = None if math.isnan(onsets[i]) else onsets[i]
        out.append((fov, trigger, Row(reaction, outcome.outcome, outcome.reason, warning_time,
                                      onset, outcome.impact_speed_mps,
                                      outcome.speed_reduction_mps, 1.0, sources[i])))
    return out


def _prime(work: CaseWork, config: ModelConfig,
           decisions: Sequence[tuple[Sequence[Decision | None], Decision | None]],
           steps: NDArray[np.int64]) -> None:
    """Compute the counterfactuals of every grid onset the bins can reach, in one pass."""
    lowest = []
    for warnings, aeb in decisions:
        for warning in warnings:
            if warning is not None and warning.time_s is not None:
                lowest.append(round(warning.time_s * _PER_SECOND) + int(steps[0]))
        if aeb is not None and aeb.time_s is not None:
            lowest.append(round(aeb.time_s * _PER_SECOND))
    low = min(lowest, default=0)
    if low < 0:
        work.on_grid(config, effective_decel(work.case, config), np.array([low]))


def evaluate_config(work: CaseWork, config: ModelConfig, fovs: Sequence[float],
                    triggers: Sequence[float], reactions: Sequence[float]
                    ) -> list[tuple[float, float, Row]]:
    """Every (FOV, trigger, reaction) of one configuration on one case, in grid order.

    :returns: ``(fov, trigger, row)``; with a reaction distribution one group of rows per
        (FOV, trigger) and ``reactions`` unused
    """
    case = work.case
    window = decision_window(case, config, triggers)
    series = work.series(config, fovs, window)
    ttc = work.ttc_of(config, ttc_limit(config, triggers))
    looming = stages.DRIVER.model(config.driver_model) is not None
    steps: NDArray[np.int64] | None = None
    probs: FloatArray | None = None
    if not looming:
        found = reaction_bins(work, config, None)
        if found is not None:
            steps, probs = found
    decisions = [fcw_decisions(case, config, detected, triggers, ttc) for detected in series]
    if looming:
        return _looming_rows(work, config, fovs, triggers, decisions)
    if steps is None:
        return _fixed_rows(work, config, fovs, triggers, reactions, decisions)
    _prime(work, config, decisions, steps)
    out: list[tuple[float, float, Row]] = []
    for fov, (warnings, aeb) in zip(fovs, decisions, strict=True):
        for trigger, warning in zip(triggers, warnings, strict=True):
            for row in brake_rows(work, config, warning, aeb, steps, probs, None):
                out.append((fov, trigger, row))
    return out


def _looming_rows(work: CaseWork, config: ModelConfig, fovs: Sequence[float],
                  triggers: Sequence[float],
                  decisions: Sequence[tuple[Sequence[Decision | None], Decision | None]]
                  ) -> list[tuple[float, float, Row]]:
    """The rows of ``driver.model = looming`` (M11): each warning its own reaction bins,
    the counterfactuals of every onset on the grid computed in one pass."""
    bins = [[reaction_bins(work, config, warning) for warning in warnings]
            for warnings, _ in decisions]
    lowest = []
    for (warnings, aeb), found in zip(decisions, bins, strict=True):
        for warning, pair in zip(warnings, found, strict=True):
            if warning is not None and warning.time_s is not None and pair is not None:
                lowest.append(round(warning.time_s * _PER_SECOND) + int(pair[0][0]))
        if aeb is not None and aeb.time_s is not None:
            lowest.append(round(aeb.time_s * _PER_SECOND))
    low = min(lowest, default=0)
    if low < 0 and sum(pair[0].shape[0] for found in bins for pair in found
                       if pair is not None) > _FEW_ONSETS * len(fovs):
        # many onsets (Monte Carlo draws): the grid table in one pass
        work.on_grid(config, effective_decel(work.case, config), np.array([low]))
    out: list[tuple[float, float, Row]] = []
    for fov, (warnings, aeb), found in zip(fovs, decisions, bins, strict=True):
        for trigger, warning, pair in zip(triggers, warnings, found, strict=True):
            assert pair is not None
            for row in brake_rows(work, config, warning, aeb, pair[0], pair[1], None):
                out.append((fov, trigger, row))
    return out
