# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The lockstep run of cases over a grid (shared/SPEC-stream.md 3, 5): ``sweep --engine stream``.

Every (case, model setting, FOV, trigger, reaction) is a closed-loop run of its own, on its
own interval of simulated time (:mod:`.topics`); a reaction distribution is one run per
reaction bin (``driver.integration exact``) or per distinct draw (``mc:N,SEED``, the draws
of the core's generator), merged into rows by
:func:`fcw_ros.core.models.pipeline.merge_bins` exactly as the core merges its bins. The
player publishes step k + 1 only when the evaluator has every waited-for stage's answer of
step k; a stage that does not answer within ``step_timeout_s`` of wall time stalls the
case (SPEC-stream 3): the combinations evaluated before keep their rows, the stalled one
and every later one of the case get a row ``not_evaluated`` with reason ``stalled``
(:meth:`~fcw_ros.core.evaluate.OutcomeRecord.not_evaluated`; the case is not run on), it is
reported, and the run goes on with the next case -- unless the stage has left the topics,
then the remaining cases are not run (missing, for ``--resume``).

Transport (:mod:`.transport`): ``direct`` when every stage is ours and nothing runs in
real time (``auto``), else DDS.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
import copy
from dataclasses import dataclass, field
import math
import time
from typing import Any

import numpy as np
from numpy.typing import NDArray

from fcw_ros.core.case import Case, DT
from fcw_ros.core.errors import ParameterError
from fcw_ros.core.evaluate import OutcomeRecord
from fcw_ros.core.models.keys import ModelConfig
from fcw_ros.core.models.looming import MIN_REACTION_STEPS
from fcw_ros.core.models.pipeline import (
    Bins,
    CaseWork,
    Decision,
    merge_bins,
    OUTCOME_KINDS,
    reaction_bins,
    REASON_CODE,
    Row,
)
from fcw_ros.core.models.stages import DRIVER
from fcw_ros.core.outcome import STALLED
from fcw_ros.core.params import ParamGrid
from fcw_ros.nodes.stream import topics as tp
from fcw_ros.nodes.stream.evaluator import RemoteEvaluator, RunResult, StreamEvaluator
from fcw_ros.nodes.stream.options import StreamOptions
from fcw_ros.nodes.stream.player import step_time, StreamPlayer
from fcw_ros.nodes.stream.stages import (
    DriverStage,
    FcwStage,
    RUN_GAP_NS,
    SensorStage,
    StageSettings,
)
from fcw_ros.nodes.stream.transport import Bus, DirectBus, RosBus

__all__ = ['GroupRunner', 'StreamOptions', 'StreamRun', 'case_records', 'check_external',
           'run_cases']

STAGE_CLASSES = {'sensor': SensorStage, 'fcw': FcwStage, 'driver_model': DriverStage}


def check_external(text: str | Sequence[str]) -> tuple[str, ...]:
    """The stages of ``--external STAGE[,STAGE]`` (``sensor``, ``fcw``, ``driver_model``,
    ``evaluator``).

    :raises ParameterError: an unknown stage
    """
    items = [s.strip() for s in (text.split(',') if isinstance(text, str) else text)]
    out = []
    for item in items:
        if not item:
            continue
        name = 'driver_model' if item == 'driver' else item
        if name not in tp.EXTERNAL:
            raise ParameterError('external', f'unknown stage {item!r} (allowed: '
                                 f'{", ".join(tp.EXTERNAL)})')
        if name not in out:
            out.append(name)
    return tuple(out)


@dataclass
class StreamRun:
    """What :func:`run_cases` did."""

    finished: set[str] = field(default_factory=set)
    stalled: list[str] = field(default_factory=list)
    stalled_rows: int = 0
    notes: list[str] = field(default_factory=list)
    steps: int = 0
    runs: int = 0
    messages: int = 0
    interrupted: bool = False
    transport: str = ''


@dataclass(frozen=True)
class StepView:
    """One answered step, as the markers see it.

    :param case: the case
    :param stamp_ns: the step's stamp
    :param t_s: its case time
    :param state: the car and road user published (:class:`~.player.CarState`)
    :param settings: the run's settings
    :param parts: the step's messages as the evaluator joined them (topic -> message)
    :param braking: whether a brake request acts on the car
    """

    case: Case
    stamp_ns: int
    t_s: float
    state: Any
    settings: StageSettings
    parts: dict[str, Any]
    braking: bool


class _Recorder:
    """The run's MCAP: every stream message as published or received, serialised by the
    project's CDR codec (:mod:`fcw_ros.io.msgs.cdr`, from the message's fields; the bytes
    rclpy writes but for the padding, which the codec zeroes), stamped with its simulated
    time, and the viewer markers of each step (:mod:`fcw_ros.report.markers`, built from
    :class:`StepView` by :func:`step_scene`)."""

    def __init__(self, path: str, markers: bool):
        from fcw_ros.io.bag import BagRecorder  # noqa: PLC0415
        from fcw_ros.io.msgs.cdr import codec  # noqa: PLC0415

        topics = dict(tp.STREAM_TOPICS)
        if markers:
            topics[tp.MARKERS] = 'visualization_msgs/msg/MarkerArray'
        self.bag = BagRecorder(path, topics, qos_depth=tp.STREAM_QOS_DEPTH)
        self._encode = {topic: codec(name).encode_fields
                        for topic, name in tp.STREAM_TOPICS.items()}
        self.markers = markers
        self._base_ns = 0
        self._static: list[Any] = []

    def tap(self, topic: str, msg: Any) -> None:
        stamp = msg.clock if topic == tp.CLOCK else msg.header.stamp
        self.bag.write(topic, self._encode[topic](msg), stamp.sec * 1_000_000_000 + stamp.nanosec)

    def begin(self, case: Case, stamp_ns: int) -> None:
        """The once-per-run markers: clear the last case, draw the occluders."""
        if not self.markers:
            return
        from fcw_ros.report.markers import case_markers, clear_markers, marker_array_cdr  # noqa: PLC0415

        self._base_ns = stamp_ns
        self._static = case_markers(
            [[(float(x), float(y)) for x, y in o.polygon] for o in case.occluders])
        sec, nanosec = divmod(stamp_ns, 1_000_000_000)
        self.bag.write(tp.MARKERS, marker_array_cdr([clear_markers(), *self._static], sec,
                                                    nanosec), stamp_ns)

    def step(self, view: StepView) -> None:
        """The markers of one answered step, every ``MARKER_EVERY_STEPS`` steps of the run
        (with the occluders again, so that a viewer that seeks still shows them)."""
        if not self.markers:
            return
        from fcw_ros.report.markers import (  # noqa: PLC0415
            marker_array_cdr,
            MARKER_EVERY_STEPS,
            step_markers,
        )

        if (view.stamp_ns - self._base_ns) // tp.STEP_NS % MARKER_EVERY_STEPS:
            return
        sec, nanosec = divmod(view.stamp_ns, 1_000_000_000)
        specs = [*self._static, *step_markers(step_scene(view))]
        self.bag.write(tp.MARKERS, marker_array_cdr(specs, sec, nanosec), view.stamp_ns)

    def close(self) -> int:
        self.bag.close()
        return sum(self.bag.counts.values())


def step_scene(view: StepView) -> Any:
    """The :class:`fcw_ros.report.markers.StepScene` of one step: the car and road user as
    published, the sensor cone of the run, the FCW's answer and the brake request acting."""
    from fcw_ros.report.markers import Box, SensorCone, StepScene  # noqa: PLC0415

    case, state, config = view.case, view.state, view.settings.config
    fcw = view.parts.get(tp.FCW_STATE)
    brake = view.parts.get(tp.BRAKE_REQUEST)
    return StepScene(
        case.case_id, view.t_s, Box(state.x, state.y, state.yaw, case.car.length, case.car.width),
        (Box(state.cyc_x, state.cyc_y, state.cyc_yaw, case.cyclist.length, case.cyclist.width),),
        SensorCone(view.settings.fov_deg, float(config.sensor_range_m),
                   float(config.sensor_mount_x), float(config.sensor_mount_y)),
        bool(fcw.warning) if fcw is not None else False,
        float(fcw.ttc_s) if fcw is not None else math.inf,
        float(brake.decel_mps2) if brake is not None and view.braking else 0.0)


def _record_types() -> dict[str, tuple[Any, Any]]:
    from geometry_msgs.msg import PolygonStamped  # noqa: PLC0415
    from nav_msgs.msg import Odometry  # noqa: PLC0415
    from rosgraph_msgs.msg import Clock  # noqa: PLC0415

    from fcw_msgs.msg import (  # noqa: PLC0415
        BrakeRequest,
        FcwState,
        StreamDetections,
        StreamObjects,
        StreamOccluders,
        StreamTTC,
    )

    step, latched = tp.step_qos(), tp.latched_qos()
    return {tp.CLOCK: (Clock, step), tp.EGO: (Odometry, step),
            tp.EGO_FOOTPRINT: (PolygonStamped, latched), tp.OBJECTS: (StreamObjects, step),
            tp.OCCLUDERS: (StreamOccluders, latched), tp.GROUND_TRUTH_TTC: (StreamTTC, step),
            tp.DETECTIONS: (StreamDetections, step), tp.FCW_STATE: (FcwState, step),
            tp.BRAKE_REQUEST: (BrakeRequest, step)}


def _check_grid_on_dt(grid: ParamGrid) -> None:
    for reaction in grid.reactions_s:
        if abs(reaction / DT - round(reaction / DT)) > 1e-6:
            raise ParameterError('reaction_s', f'the stream steps on dt = {DT:g} s: reaction '
                                 f'{reaction:g} s is not a multiple of it')


class _System:
    """The nodes of a stream run on one bus."""

    def __init__(self, options: StreamOptions, report: Callable[[str], None]):
        self.options = options
        transport = options.transport
        if transport == 'auto':
            transport = 'dds' if options.external or options.realtime else 'direct'
        self.transport = transport
        self.recorder = _Recorder(options.bag_path, options.markers) if options.bag_path \
            else None
        self.bus: Bus
        if transport == 'direct':
            direct = DirectBus()
            if self.recorder is not None:
                direct.taps.append(self.recorder.tap)
            self.bus = direct
        elif transport == 'dds':
            ros = RosBus(record=_record_types() if self.recorder is not None else None)
            if self.recorder is not None:
                ros.taps.append(self.recorder.tap)
            self.bus = ros
        else:
            raise ParameterError('transport', f'unknown transport {transport!r} (auto, direct, '
                                 'dds)')
        self.stages = {name: STAGE_CLASSES[name](self.bus.port(name), report)
                       for name in tp.STAGES if name not in options.external}
        self.player = StreamPlayer(self.bus.port('player'), report,
                                   scenarios=transport == 'dds')
        self.player.realtime = options.realtime is not None
        self.evaluator: StreamEvaluator | RemoteEvaluator
        if tp.EVALUATOR in options.external:
            if transport != 'dds' or options.realtime is not None:
                raise ParameterError('external', 'an external evaluator needs lockstep over DDS'
                                     ' (no --realtime, --transport auto or dds)')
            self.evaluator = RemoteEvaluator(self.bus.port('evaluator'), self.player, report)
        else:
            self.evaluator = StreamEvaluator(self.bus.port('evaluator'), tp.STAGES, report)
        self.nodes = _Nodes(self.bus, self.stages, self.player, self.evaluator)

    def wait_matched(self) -> bool:
        """DDS: wait until every stage's answer topic has a publisher and our publishers
        have their subscribers (the external nodes' as far as they are known)."""
        if not isinstance(self.bus, RosBus):
            return True
        bus = self.bus
        node = bus.node('player')
        wanted: dict[str, int] = {}
        for topic, _ in bus.subscriptions:
            wanted[topic] = wanted.get(topic, 0) + 1

        answers = [*tp.ANSWER_TOPICS.values()]
        if tp.EVALUATOR in self.options.external:
            answers.append(tp.OUTCOME)

        def matched() -> bool:
            for topic in answers:
                if node.count_publishers(topic) < 1:
                    return False
            for topic, pub in bus.publishers:
                if pub.get_subscription_count() < wanted.get(topic, 0):
                    return False
            return True

        ok = bus.spin_until(matched, self.options.match_timeout_s)
        if ok and self.options.external:   # let the external side match our publishers too
            bus.spin_until(lambda: False, 1.0)
        return ok

    def gone(self) -> list[str]:
        """DDS: the external stages whose answer topic has no publisher any more."""
        if not isinstance(self.bus, RosBus):
            return []
        node = self.bus.node('player')
        return [stage for stage in self.options.external
                if node.count_publishers(tp.ANSWER_TOPICS.get(stage, tp.OUTCOME)) < 1]

    def close(self) -> int:
        self.bus.close()
        return self.recorder.close() if self.recorder is not None else 0


_PROBE_STEPS = MIN_REACTION_STEPS
"""The reaction (steps of dt) of the run that finds a looming driver's warning: the
accumulator's earliest onset (M11), so that a bin at it reuses that run."""


def _looming_bins(work: CaseWork, config: ModelConfig, fov: float, trigger: float,
                  run_group: GroupRunner
                  ) -> tuple[tuple[NDArray[np.int64], NDArray[np.float64]], RunResult] | None:
    """``driver.model = looming`` (M11): the reaction bins of this combination's warning,
    :func:`fcw_ros.core.models.pipeline.reaction_bins` of the warning a first run found
    (the warning does not depend on the driver, who brakes after it), and that run; None
    when it stalled."""
    probe = run_group(work, config, fov, trigger, [_PROBE_STEPS * DT])
    if probe[0] is None:
        return None
    warned = probe[0].warning_time_s
    bins = reaction_bins(work, config, None if warned is None else Decision(warned, ''))
    assert bins is not None
    return bins, probe[0]


def run_cases(cases: Sequence[Case], grid: ParamGrid, *, options: StreamOptions,
              deliver: Callable[[Case, list[OutcomeRecord]], None],
              progress: Callable[[int], None] | None = None,
              stop: Callable[[], bool] | None = None) -> StreamRun:
    """Every case over the grid in closed loop; each finished case's records to ``deliver``.

    :raises ParameterError: bad stream options, a reaction off the dt grid, or the external
        stages' topics not matched within ``match_timeout_s``
    """
    grid.validate()
    _check_grid_on_dt(grid)
    outcome = StreamRun()

    def report(text: str) -> None:
        outcome.notes.append(text)

    system = _System(options, report)
    outcome.transport = system.transport
    try:
        if not system.wait_matched():
            raise ParameterError('external', 'the stages '
                                 f'{", ".join(options.external) or "(ours)"} did not match '
                                 f'the stream topics within {options.match_timeout_s:g} s')
        next_base = RUN_GAP_NS
        for done, case in enumerate(cases):
            if stop is not None and stop():
                outcome.interrupted = True
                break
            records, next_base, stalled = _run_case(system, case, grid, next_base, outcome)
            deliver(case, records)
            if stalled:
                outcome.stalled.append(case.case_id)
                outcome.stalled_rows += sum(not r.is_evaluated for r in records)
                gone = system.gone()
                if gone:
                    outcome.notes.append(f'stage(s) {", ".join(gone)} no longer on the '
                                         'stream topics: the remaining cases are not run')
                    if progress is not None:
                        progress(done + 1)
                    break
            else:
                outcome.finished.add(case.case_id)
            if progress is not None:
                progress(done + 1)
    finally:
        outcome.messages = system.close()
    return outcome


GroupRunner = Callable[[CaseWork, ModelConfig, float, float, Sequence[float]],
                      'list[RunResult | None]']
"""Runs one (setting, FOV, trigger) at each reaction: ``(work, config, fov, trigger,
reactions) -> results``, one per reaction, None for a run that stalled and for every run
after it (not made)."""


@dataclass(frozen=True)
class _Records:
    """The records of one model setting of a case."""

    case: Case
    v_orig: float
    grid_values: tuple[str, ...]
    reaction_model: str

    def record(self, fov: float, trigger: float, row: Row) -> OutcomeRecord:
        """The record of an evaluated row."""
        return OutcomeRecord.of(self.case, fov, trigger, row,
                                original_impact_speed_mps=self.v_orig,
                                grid_values=self.grid_values, reaction_model=self.reaction_model)

    def stalled(self, fov: float, trigger: float, reaction: float | None) -> OutcomeRecord:
        """The ``not_evaluated`` row (reason ``stalled``) of a combination; ``reaction``
        None for a distribution."""
        return OutcomeRecord.not_evaluated(self.case, fov, trigger, reaction, STALLED,
                                           grid_values=self.grid_values,
                                           reaction_model=self.reaction_model)


def case_records(case: Case, grid: ParamGrid, run_group: GroupRunner
                 ) -> tuple[list[OutcomeRecord], bool]:
    """The outcome records of one case over the grid, each combination's runs made by
    ``run_group``, in the core's order (model settings, then FOV, trigger, reaction), and
    whether a run stalled.

    From the first run that stalls on, nothing more is run: that run's combination and
    every later one of the case get their ``not_evaluated`` row (reason ``stalled``): one
    per reaction of a fixed reaction (the reactions whose runs ended keep their rows), one
    per combination of a reaction distribution (its rows merge every bin's run).
    """
    work = CaseWork(case)
    v_orig = float(case.car.track.speed[-1])
    records: list[OutcomeRecord] = []
    paper = grid.paper_method()
    stalled = False
    for setting in grid.settings():
        config = setting.config
        model = config.reaction_model
        looming = DRIVER.model(config.driver_model) is not None
        bins = None if looming else reaction_bins(work, config, None)
        fixed = bins is None and not looming
        make = _Records(case, v_orig, () if paper else setting.values,
                        'fixed' if paper else model)
        record, not_run = make.record, make.stalled
        for fov in grid.fovs_deg:
            for trigger in grid.triggers_s:
                if stalled:
                    records += ([not_run(fov, trigger, float(r)) for r in grid.reactions_s]
                                if fixed else [not_run(fov, trigger, None)])
                    continue
                probe: RunResult | None = None
                if looming:   # the bins of this combination's warning
                    found = _looming_bins(work, config, float(fov), float(trigger), run_group)
                    if found is None:
                        stalled = True
                        records.append(not_run(fov, trigger, None))
                        continue
                    bins, probe = found
                if bins is None:
                    reactions = [float(r) for r in grid.reactions_s]
                else:
                    reactions = [int(k) * DT for k in bins[0].tolist()]
                steps = [round(r / DT) for r in reactions]
                todo = [r for r, k in zip(reactions, steps, strict=True)
                        if probe is None or k != _PROBE_STEPS]
                results = run_group(work, config, float(fov), float(trigger), todo) \
                    if todo else []
                if probe is not None and len(todo) < len(reactions):
                    results.insert(steps.index(_PROBE_STEPS), probe)
                if bins is None:
                    for reaction, result in zip(reactions, results, strict=True):
                        if result is None:
                            stalled = True
                            records.append(not_run(fov, trigger, reaction))
                            continue
                        records += [record(fov, trigger, row) for row in _rows(
                            StageSettings(config, float(fov), float(trigger), reaction),
                            [result], None, None)]
                elif any(result is None for result in results):
                    stalled = True
                    records.append(not_run(fov, trigger, None))
                else:
                    records += [record(fov, trigger, row) for row in _rows(
                        StageSettings(config, float(fov), float(trigger), 0.0),
                        [r for r in results if r is not None], bins[0], bins[1])]
    return records, stalled


def _run_case(system: _System, case: Case, grid: ParamGrid, base_ns: int,
              outcome: StreamRun) -> tuple[list[OutcomeRecord], int, bool]:
    base = [base_ns]

    def run_group(work: CaseWork, config: ModelConfig, fov: float, trigger: float,
                  reactions: Sequence[float]) -> list[RunResult | None]:
        results, base[0] = _run_group(system, work, config, fov, trigger, reactions, base[0],
                                      outcome)
        return results

    records, stalled = case_records(case, grid, run_group)
    return records, base[0], stalled


def _rows(settings: StageSettings, results: Sequence[RunResult],
          steps: NDArray[np.int64] | None, probs: NDArray[np.float64] | None) -> list[Row]:
    """The rows of one combination from its runs (one per bin), merged as the core does."""
    n = len(results)
    fixed = steps is None
    reactions = (np.array([settings.reaction_s]) if fixed else
                 np.asarray(steps, dtype=np.float64) / round(1.0 / DT))
    onsets = np.array([math.nan if r.brake_time_s is None else r.brake_time_s for r in results])
    bins = Bins(reactions, np.ones(1) if fixed else np.asarray(probs, dtype=np.float64), onsets,
                np.array([r.source == 'aeb' for r in results], dtype=np.bool_),
                np.array([REASON_CODE[r.reason] for r in results], dtype=np.int64),
                np.zeros(n), np.array([r.reason == '' for r in results], dtype=np.bool_), fixed)
    kind = np.array([OUTCOME_KINDS.index(r.outcome) for r in results], dtype=np.int64)
    speed = np.array([r.impact_speed_mps for r in results])
    reduction = np.array([r.speed_reduction_mps for r in results])
    warning = results[0].warning_time_s    # the runs share the steps up to the warning
    return merge_bins(bins, kind, bins.reason, speed, reduction, warning)


@dataclass
class _Nodes:
    """The nodes of a run on their bus (what a shared prefix copies)."""

    bus: Bus
    stages: dict[str, Any]
    player: StreamPlayer
    evaluator: StreamEvaluator | RemoteEvaluator


MAX_AFTER_IMPACT_S = 60.0
"""A run still going this long after t = 0 ends as stalled (assumed: every decision of the
project's models is taken within seconds of the impact time; a bound so no run can hang)."""
_NEVER_S = 1e6
"""The reaction of the shared timeline's driver (it never brakes from the warning)."""


def _begin(system: _System, nodes: _Nodes, work: CaseWork, settings: StageSettings,
           base_ns: int, *, reaction_s: float) -> None:
    for stage in nodes.stages.values():
        stage.configure(settings)
        stage.prepare(work)
    if isinstance(nodes.evaluator, RemoteEvaluator):
        nodes.evaluator.begin(work, settings.config, base_ns, reaction_s=reaction_s,
                              settings=settings)
    else:
        nodes.evaluator.begin(work, settings.config, base_ns, reaction_s=reaction_s)
    nodes.player.begin(work, settings.config, base_ns)
    if system.recorder is not None:
        system.recorder.begin(work.case, base_ns)


def _run_one(system: _System, work: CaseWork, settings: StageSettings, base_ns: int,
             outcome: StreamRun) -> tuple[RunResult | None, int]:
    """One closed-loop run; None when a stage stalled."""
    nodes = system.nodes
    _begin(system, nodes, work, settings, base_ns, reaction_s=settings.reaction_s)
    result, last = _advance(system, nodes, work, settings, 0, outcome)
    if result is not None:
        outcome.runs += 1
    return result, _next_base(nodes.player.stamp_of(last))


def _run_group(system: _System, work: CaseWork, config: ModelConfig, fov: float,
               trigger: float, reactions: Sequence[float], base_ns: int, outcome: StreamRun
               ) -> tuple[list[RunResult | None], int]:
    """The runs of one (setting, FOV, trigger) at each reaction: a result per reaction,
    None for the run that stalled and every run not made after it.

    In one process with only our nodes (direct transport, no recording) the runs share
    their steps up to each one's first brake request (SPEC-stream 5): one timeline runs
    with a driver that does not brake from the warning; at the step a reaction's request is
    due, the whole node system is copied and the copy goes on with that reaction. A
    reaction whose request would come after the timeline has ended (the AEB braked first,
    or nothing can come) has the timeline's result. The results equal separate runs: every
    node's state at the copy is the one a separate run has there.
    """
    share = (system.transport == 'direct' and system.recorder is None
             and system.options.realtime is None and len(reactions) > 1
             and 'driver_model' in system.stages)
    if not share:
        results: list[RunResult | None] = []
        for reaction in reactions:
            result, base_ns = _run_one(system, work, StageSettings(config, fov, trigger,
                                                                   float(reaction)),
                                       base_ns, outcome)
            results.append(result)
            if result is None:
                return results + [None] * (len(reactions) - len(results)), base_ns
        return results, base_ns
    nodes = system.nodes
    main = StageSettings(config, fov, trigger, _NEVER_S)
    _begin(system, nodes, work, main, base_ns, reaction_s=max(reactions))
    pending = {i: round(float(r) / DT) for i, r in enumerate(reactions)}
    found: dict[int, RunResult] = {}
    last_used = [0]
    driver = nodes.stages['driver_model']
    memo_seed = [work, work.case, config, work.kinematics, nodes.player._types,
                 getattr(nodes.stages.get('sensor'), '_polygons', None)]

    def fork(k: int) -> bool:
        warned = driver.warning_ns
        if warned is None:
            return True
        warn_k = (warned - base_ns) // tp.STEP_NS
        for i, steps in sorted(pending.items()):
            if warn_k + steps != k:
                continue
            del pending[i]
            memo: dict[int, Any] = {id(obj): obj for obj in memo_seed if obj is not None}
            clone: _Nodes = copy.deepcopy(nodes, memo)
            settings = StageSettings(config, fov, trigger, float(reactions[i]))
            clone.stages['driver_model'].configure(settings)
            clone.stages['driver_model'].restart_onset()
            clone.evaluator.reaction_s = float(reactions[i])
            result, last = _advance(system, clone, work, settings, k, outcome)
            last_used[0] = max(last_used[0], last)
            if result is None:
                return False
            found[i] = result
            outcome.runs += 1
        return True

    result, last = _advance(system, nodes, work, main, 0, outcome, before_step=fork)
    last_used[0] = max(last_used[0], last)
    base_after = _next_base(nodes.player.stamp_of(last_used[0]))
    if result is None or len(found) + len(pending) != len(reactions):
        # a fork or the timeline stalled: the reactions forked before keep their results
        return [found.get(i) for i in range(len(reactions))], base_after
    outcome.runs += len(pending)
    for i in pending:
        found[i] = result
    return [found[i] for i in range(len(reactions))], base_after


def _never() -> bool:
    return False


def _advance(system: _System, nodes: _Nodes, work: CaseWork, settings: StageSettings,
             first: int, outcome: StreamRun,
             before_step: Callable[[int], bool] | None = None) -> tuple[RunResult | None, int]:
    """Step a begun run from step ``first`` until the evaluator ends it: ``(result, last
    step)``, the result None when a stage stalled (reported)."""
    player, evaluator, bus = nodes.player, nodes.evaluator, nodes.bus
    realtime = system.options.realtime
    timeout = system.options.step_timeout_s
    recorder = system.recorder
    k = first
    start = time.monotonic()
    while True:
        if before_step is not None and not before_step(k):
            return None, k
        state = player.publish_step(k)

        def answered(step: int = k, stamp: int = player.stamp_of(k)) -> bool:
            # and the player has the step's brake request (it comes to the evaluator's and
            # the player's subscriptions in either order over DDS): the next step's pose
            # shows a request of this one (SPEC-stream 4)
            return evaluator.done_step >= step and player.heard_ns >= stamp

        if realtime is None:
            done = bus.spin_until(answered, timeout)
        else:   # on the wall clock: the step is evaluated with what has come by the next
            due = start + (k + 1 - first) * DT / realtime
            bus.spin_until(answered, max(0.0, due - time.monotonic()))
            stamp = player.stamp_of(k)

            def published(stamp: int = stamp) -> bool:   # the player's own step has come
                return (evaluator.has_answer(stamp, tp.EGO)
                        and evaluator.has_answer(stamp, tp.OBJECTS))

            done = bus.spin_until(published, timeout)
            evaluator.force(stamp)
            # the wall clock sets the pace: the next step is not published before its time,
            # also when every stage answered at once (messages keep flowing meanwhile)
            bus.spin_until(_never, max(0.0, due - time.monotonic()))
            time.sleep(max(0.0, due - time.monotonic()))
        outcome.steps += 1
        if recorder is not None and done:
            recorder.step(StepView(work.case, player.stamp_of(k), step_time(work.case, k),
                                   state, settings, evaluator.last_parts,
                                   evaluator.vehicle.braking))
        if not done:
            missing = [name for name in tp.STAGES
                       if not evaluator.has_answer(player.stamp_of(k), tp.ANSWER_TOPICS[name])]
            outcome.notes.append(
                f'stalled: case {work.case.case_id} (FOV {settings.fov_deg:g}, trigger '
                f'{settings.trigger_ttc_s:g}, reaction {settings.reaction_s:g}): no answer of '
                f'{", ".join(missing) or "the evaluator"} for step {k} within {timeout:g} s')
            return None, k
        if evaluator.finished:
            return evaluator.result, k
        if step_time(work.case, k) > MAX_AFTER_IMPACT_S:
            outcome.notes.append(
                f'stalled: case {work.case.case_id} (FOV {settings.fov_deg:g}, trigger '
                f'{settings.trigger_ttc_s:g}, reaction {settings.reaction_s:g}): no end '
                f'{MAX_AFTER_IMPACT_S:g} s after the impact time')
            return None, k
        k += 1


def _next_base(last_ns: int) -> int:
    return (last_ns + RUN_GAP_NS) // RUN_GAP_NS * RUN_GAP_NS + RUN_GAP_NS
