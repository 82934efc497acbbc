# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The ``evaluator`` node: the outcome of every brake command, the bag and the tables.

Subscribes to ``/fcw/scenario`` (the case is validated and kept by id), ``/fcw/warnings``
(the warning times of the records) and ``/fcw/brake_commands``; once the three parts of a
case are there it evaluates every command with the core (SPEC.md sections 5 and 6; the
reaction bins of SPEC-models M4 / M5 entries merged per combination by
:func:`fcw_ros.core.models.pipeline.bin_rows`, as the core does) and
publishes one ``fcw_msgs/Outcomes`` per case on ``/fcw/outcomes``. A malformed scenario
gives an error log naming the case and the field, and an ``Outcomes`` message with
``valid = false`` and ``error`` set; the graph goes on.

A run is the cases announced by the scenarios (``index`` 0 to ``count - 1``). An evaluator
left running (no ``shutdown_when_done``) can see a case again, e.g. when a case player is
started once more: the new result **replaces** the earlier one, with a warning, so the
tables hold every case once, as last evaluated; a scenario whose index is already done
starts a new run.

It also records every /fcw topic, as received (serialised CDR), into an MCAP bag in
rosbag2 layout with the message definitions embedded (``bag_path``; it subscribes to
``/fcw/detections`` for that, with or without a bag, so the graph looks the same to the
case_player), appends the records of each case to ``outcomes_csv`` as soon as they are
known (flushed, so an interrupted run keeps every finished case), and writes ``summary_csv``
each time a run is complete and on shutdown (``outcomes_csv`` is then rewritten when a case
was replaced, or, with ``sort_on_finish``, finished out of order). :meth:`EvaluatorNode.close`
finalises all three; it runs on shutdown and SIGINT.

summary_csv is the core's (:func:`fcw_ros.core.uncertainty.summarize_with_benefit`, default
curves, no intervals): when a case is not a cyclist (the scenario's ``vru_type``) it ends with
the ``VRU-<type>`` groups, and ``road_users.csv`` is written beside it
(:mod:`fcw_ros.core.road_users`), as ``sweep`` writes them. With ``append``, the types of the
earlier cases come from the ``road_users.csv`` beside summary_csv (none there: cyclists).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
import contextlib
import dataclasses
from pathlib import Path
import time
from typing import Any

import numpy as np
from rclpy.task import Future

from fcw_msgs.msg import BrakeCommands, Detections, Outcomes, Scenario, Warnings
from fcw_ros.core.case import Case
from fcw_ros.core.columns import Coded, join_records, OutcomeColumns
from fcw_ros.core.driver import BrakeCommand
from fcw_ros.core.errors import CaseError, FcwError, OutputError, ParameterError
from fcw_ros.core.evaluate import OutcomeRecord
from fcw_ros.core.fcw import Warning
from fcw_ros.core.models import PAPER, value_text
from fcw_ros.core.models.pipeline import bin_rows, Bins, CaseWork
from fcw_ros.core.outcome import CaseKinematics, evaluate_brakes, Outcome
from fcw_ros.core.results import (
    OutcomeWriter,
    read_outcomes_csv,
    write_outcomes_csv,
)
from fcw_ros.core.road_users import (
    read_road_users_csv,
    road_users_beside,
)
from fcw_ros.core.uncertainty import BenefitOptions, summarize_with_benefit
from fcw_ros.io.bag import (
    BagRecorder,
    BRAKE_COMMANDS_TOPIC,
    check_new_bag,
    DETECTIONS_TOPIC,
    FCW_TOPICS,
    OUTCOMES_TOPIC,
    SCENARIO_TOPIC,
    WARNINGS_TOPIC,
)
from fcw_ros.io.messages import (
    brake_commands_from_msg,
    decode_brake_commands,
    decode_warnings,
    DecodedScenario,
    encode_outcomes,
    grid_rows,
    peek_case_id,
    python_values,
    SHARED_SCENARIO_DECODER,
    warnings_from_msg,
)
from fcw_ros.io.run_files import write_summary_tables
from fcw_ros.nodes.interface import NodeInterface
from fcw_ros.nodes.joining import PendingCases
from fcw_ros.nodes.model_keys import GRID_PARAM
from fcw_ros.nodes.parameters import finite, FRAME_ID_PARAM, Param, QOS_DEPTH_PARAM, ValidatedNode
from fcw_ros.nodes.qos import pipeline_qos
from fcw_ros.nodes.run import run_node

__all__ = ['CaseResult', 'EVALUATOR_PARAMS', 'EvaluatorNode', 'INTERFACE', 'evaluate_commands',
           'main']


def _path(name: str) -> Callable[[str], str]:
    def check(value: str) -> str:
        if not isinstance(value, str):
            raise ParameterError(name, 'expected a path string')
        return value
    return check


EVALUATOR_PARAMS = (
    Param('bag_path', '', 'Directory of the MCAP bag (rosbag2 layout) recording every /fcw '
          "topic; it must not exist yet. '' records nothing.", check=_path('bag_path'),
          read_only=True),
    Param('outcomes_csv', '', "outcomes.csv written case by case (SPEC 8); '' for none.",
          check=_path('outcomes_csv'), read_only=True),
    Param('summary_csv', '', "summary.csv written each time a run is complete and on "
          "shutdown (with road_users.csv beside it when a case is not a cyclist); '' for "
          "none.", check=_path('summary_csv'), read_only=True),
    Param('append', False, 'Continue an existing outcomes_csv (its rows count in the summary) '
          'instead of replacing it.', read_only=True),
    Param('sort_on_finish', True, 'When the run is complete, rewrite outcomes_csv in case '
          'order (the scenario index) if cases finished out of order.', read_only=True),
    Param('shutdown_when_done', False, 'Finalise bag and tables and stop once every case '
          'announced by the scenarios (their count) is done.', read_only=True),
    Param('linger_s', 2.0, 'After the last outcome, wait at most this long (s) for recorded '
          'messages still on their way (the detections of the last cases) before finishing.',
          check=lambda v: finite('linger_s', v, minimum=0.0), float_range=(0.0, 60.0)),
    GRID_PARAM,
    FRAME_ID_PARAM,
    QOS_DEPTH_PARAM,
)

INTERFACE = NodeInterface(
    'evaluator',
    'per brake command, the outcome of the counterfactual braking (SPEC.md sections 5 and 6): '
    'avoided, mitigated with the impact speed, or no effect with the reason; one Outcomes '
    'message per case. A malformed scenario is answered with valid = false.',
    subscribes=((SCENARIO_TOPIC, 'fcw_msgs/msg/Scenario'),
                (WARNINGS_TOPIC, 'fcw_msgs/msg/Warnings'),
                (BRAKE_COMMANDS_TOPIC, 'fcw_msgs/msg/BrakeCommands'),
                (DETECTIONS_TOPIC, 'fcw_msgs/msg/Detections, recorded only')),
    publishes=((OUTCOMES_TOPIC, 'fcw_msgs/msg/Outcomes'),),
    params=EVALUATOR_PARAMS, example='outcomes_csv:=outcomes.csv',
    outputs='bag_path: an MCAP bag (rosbag2 layout) of every /fcw topic; outcomes_csv and '
            'summary_csv: the tables of SPEC.md section 8.')


def evaluate_commands(case: Case, commands: Sequence[BrakeCommand], *,
                      decoded: DecodedScenario | None = None,
                      jerks: Sequence[float | None] | None = None) -> list[Outcome]:
    """The outcome of each brake command of one case, in order.

    :func:`fcw_ros.core.outcome.evaluate_brakes`: equal to
    :func:`~fcw_ros.core.outcome.evaluate_brake` command by command, the counterfactual
    computed once per distinct onset. A command with a jerk (``brake.model = ramp``,
    SPEC-models M5) brakes on the ramp from 0: :meth:`CaseKinematics.braking_outcomes` with
    that jerk, once per distinct (deceleration, jerk) and onset, as the core does.

    :param case: the case
    :param commands: its brake commands
    :param decoded: the decoded scenario of the case, whose shared kinematics are used
    :param jerks: per command, None (ideal braking) or the ramp's jerk (m/s^3)
    :raises ParameterError: on a command that applies but has no onset or a bad deceleration
    """
    kinematics = decoded.kinematics() if decoded is not None and decoded.case is case else None
    if jerks is None or all(j is None for j in jerks):
        return evaluate_brakes(case, commands, kinematics=kinematics)
    ideal = [i for i, j in enumerate(jerks) if j is None or not commands[i].applies]
    outcomes: list[Outcome | None] = [None] * len(commands)
    for i, outcome in zip(ideal, evaluate_brakes(case, [commands[i] for i in ideal],
                                                 kinematics=kinematics), strict=True):
        outcomes[i] = outcome
    groups: dict[tuple[float, float], dict[float, list[int]]] = {}
    for i, (command, jerk) in enumerate(zip(commands, jerks, strict=True)):
        if outcomes[i] is None and jerk is not None and command.brake_time_s is not None:
            groups.setdefault((command.decel_mps2, jerk), {}).setdefault(
                command.brake_time_s, []).append(i)
    shared = kinematics if kinematics is not None else CaseKinematics.of(case)
    for (decel, jerk), by_onset in groups.items():
        onsets = sorted(by_onset)
        found = shared.braking_outcomes(onsets, decel, jerk_mps3=jerk, a0=[0.0] * len(onsets))
        for onset, outcome in zip(onsets, found, strict=True):
            for i in by_onset[onset]:
                outcomes[i] = outcome
    return [outcome for outcome in outcomes if outcome is not None]


#: The fields of a record, in order (the columns of :meth:`EvaluatorNode.evaluate`).
_RECORD_FIELDS = tuple(f.name for f in dataclasses.fields(OutcomeRecord))


def _column(msg: Any, name: str, n: int, default: Any, kind: Callable[[Any], Any]) -> list[Any]:
    """A SPEC-models column of a ``BrakeCommands`` message, its default where it is empty."""
    values = python_values(getattr(msg, name, ()))
    return [kind(v) for v in values] if len(values) == n else [default] * n


def _binned_records(case: Case, fov: float, trigger: float, warning: Warning, model: str,
                    msg: Any, entries: range, commands: Sequence[tuple[float, float, Any]],
                    jerks: Sequence[float | None], a0s: Sequence[float],
                    sources: Sequence[str], row: tuple[str, ...],
                    decoded: DecodedScenario | None) -> list[OutcomeRecord]:
    """The records of one combination's reaction bins (SPEC-models M4, M5): the core's
    :func:`~fcw_ros.core.models.pipeline.bin_rows` on the bins as driver_model sent them."""
    work = CaseWork(case)
    if decoded is not None and decoded.case is case:
        work.kinematics = decoded.kinematics()
    first = commands[entries[0]][2]
    jerk = jerks[entries[0]]
    config = PAPER if jerk is None else PAPER.replace({'brake.model': 'ramp',
                                                       'brake.jerk_mps3': jerk})
    probabilities = list(getattr(msg, 'probability', ()))
    try:
        bins = Bins.of([commands[j][2].reaction_s for j in entries],
                       [float(probabilities[j]) if probabilities else 1.0 for j in entries],
                       [commands[j][2].brake_time_s for j in entries],
                       [sources[j] for j in entries], [commands[j][2].reason for j in entries],
                       [a0s[j] for j in entries], [commands[j][2].applies for j in entries],
                       fixed=model == 'fixed')
    except KeyError as exc:
        raise CaseError(case.case_id, 'reason', f'unknown reason {exc}') from None
    return [OutcomeRecord.of(case, fov, trigger, r, grid_values=row, reaction_model=model)
            for r in bin_rows(work, config, float(first.decel_mps2), bins,
                              warning.warning_time_s)]


class CaseResult:
    """What the evaluator knows of one finished case."""

    __slots__ = ('case_id', 'index', 'count', 'records', 'error')

    def __init__(self, case_id: str, index: int, count: int,
                 records: Sequence[OutcomeRecord], error: str = ''):
        self.case_id = case_id
        self.index = index
        self.count = count
        self.records = records
        self.error = error

    @property
    def valid(self) -> bool:
        return not self.error


class EvaluatorNode(ValidatedNode):
    """Scenario, warnings and brake commands in; outcomes, bag and CSV tables out.

    :param node_name: node name (default ``evaluator``)
    :param on_case: optional callback called with each :class:`CaseResult`
    :param preloaded: records of an earlier run to count in the summary (e.g. on resume)
    :param kwargs: passed to :class:`rclpy.node.Node`
    :raises FormatError: when the bag directory exists already or a table cannot be opened
    """

    def __init__(self, node_name: str = 'evaluator', *,
                 on_case: Callable[[CaseResult], None] | None = None,
                 preloaded: Sequence[OutcomeRecord] = (), **kwargs: Any):
        super().__init__(node_name, EVALUATOR_PARAMS, **kwargs)
        p = self.p
        qos = pipeline_qos(p['qos_depth'])
        self.on_case = on_case
        self.results: list[CaseResult] = []
        self.done = Future()
        self.expected_count: int | None = None
        self.runs_completed = 0
        self.replaced = 0
        self._finished: set[int] = set()
        self._by_id: dict[str, CaseResult] = {}
        self._stale_rows = False   # outcomes_csv holds rows of a replaced result
        #: names of the grid axes of the records (the grid parameter's, else the messages')
        self.grid_keys: tuple[str, ...] = tuple(name for name, _ in p['grid'])
        self._pending: PendingCases[Any] = PendingCases(('case', 'warnings', 'commands'),
                                                        capacity=2 * p['qos_depth'])
        self._closed = False
        self._preloaded = list(preloaded)
        #: case_id -> Case.vru_type of the cases evaluated (from their scenarios)
        self.vru_types: dict[str, str] = {}
        self._preloaded_types: dict[str, str] = {}
        self.bag: BagRecorder | None = None
        self.writer: OutcomeWriter | None = None
        if p['outcomes_csv']:
            path = Path(p['outcomes_csv'])
            if p['append'] and p['summary_csv'] and path.exists() and not self._preloaded:
                self._preloaded = read_outcomes_csv(path, allow_truncated=True)
                beside = road_users_beside(p['summary_csv'])
                if beside.exists():   # the road users of the earlier run's cases
                    self._preloaded_types = read_road_users_csv(beside)
            self.writer = OutcomeWriter(path, append=p['append'])
        if p['bag_path']:
            check_new_bag(p['bag_path'])
            self.bag = BagRecorder(p['bag_path'], FCW_TOPICS, qos_depth=p['qos_depth'])
        self.publisher = self.create_publisher(Outcomes, OUTCOMES_TOPIC, qos)
        self._inputs = [
            self.create_subscription(Scenario, SCENARIO_TOPIC, self.on_scenario, qos, raw=True),
            self.create_subscription(Warnings, WARNINGS_TOPIC, self.on_warnings, qos, raw=True),
            self.create_subscription(BrakeCommands, BRAKE_COMMANDS_TOPIC,
                                     self.on_brake_commands, qos, raw=True),
            # always subscribed, so the graph looks the same with or without a bag
            self.create_subscription(Detections, DETECTIONS_TOPIC, self.on_detections, qos,
                                     raw=True),
        ]
        self.settled = Future()
        self._detections_seen: set[str] = set()
        self._settle_timer: Any = None
        self._done_at = 0.0

    # ------------------------------------------------------------------ inputs

    def _record(self, topic: str, raw: bytes) -> None:
        if self.bag is not None and not self.bag.closed:
            try:
                self.bag.write(topic, raw, time.time_ns())
            except OutputError as exc:   # a full disk: no more recording
                self.fail(exc)

    def on_detections(self, raw: bytes) -> None:
        """Record the detections (they are not needed for the outcome)."""
        self._record(DETECTIONS_TOPIC, raw)
        if self.bag is not None:
            with contextlib.suppress(ValueError):
                self._detections_seen.add(peek_case_id(raw))

    def on_scenario(self, raw: bytes) -> None:
        """Record and validate a scenario; answer a malformed one with an invalid outcome."""
        self._record(SCENARIO_TOPIC, raw)
        decoded = SHARED_SCENARIO_DECODER.decode(raw, source=SCENARIO_TOPIC)
        msg, case, exc = decoded.msg, decoded.case, decoded.error
        if msg is None:   # not even a Scenario: no index to answer for
            self.get_logger().error(f'ignoring undecodable scenario: {exc}')
            return
        self._start_run_if_repeated(int(msg.index))
        self._note_count(int(msg.count))
        if case is None:
            assert exc is not None
            self.get_logger().error(f'invalid scenario: {exc}')
            self._finish(CaseResult(exc.case_id if exc.case_id != '?' else str(msg.case_id),
                                    int(msg.index), int(msg.count), [], str(exc)),
                         scenario=str(msg.scenario), weight=float(msg.weight))
            return
        self._join(case.case_id, 'case', (decoded, int(msg.index), int(msg.count)))

    def on_warnings(self, raw: bytes) -> None:
        """Record the warnings and keep them for the warning times of the records."""
        self._on_part(raw, WARNINGS_TOPIC, decode_warnings, 'warnings')

    def on_brake_commands(self, raw: bytes) -> None:
        """Record the brake commands; evaluate the case once all its parts are there."""
        self._on_part(raw, BRAKE_COMMANDS_TOPIC, decode_brake_commands, 'commands')

    def _on_part(self, raw: bytes, topic: str, decode: Callable[[bytes], Any],
                 part: str) -> None:
        """Record one upstream message and join it with the other parts of its case (an
        undecodable one is logged and left out)."""
        self._record(topic, raw)
        try:
            msg = decode(raw)
        except ValueError as exc:
            self.get_logger().error(f'ignoring undecodable {topic} message: {exc}')
            return
        self._join(str(msg.case_id), part, msg)

    def _join(self, case_id: str, part: str, value: Any) -> None:
        parts = self._pending.add(case_id, part, value)
        if parts is None:
            return
        decoded, index, count = parts['case']
        case = decoded.case
        self.vru_types[case_id] = case.vru_type
        try:
            records = self.evaluate(case, parts['warnings'], parts['commands'], decoded=decoded)
            records = self.in_grid_order(records, parts['commands'])
        except FcwError as exc:
            self.get_logger().error(f'case {case_id!r} cannot be evaluated: {exc}')
            self._finish(CaseResult(case_id, index, count, [], str(exc)),
                         scenario=case.scenario, weight=case.weight)
            return
        self._finish(CaseResult(case_id, index, count, records),
                     scenario=case.scenario, weight=case.weight)

    # ------------------------------------------------------------------ evaluation

    @staticmethod
    def evaluate(case: Case, warnings_msg: Warnings, commands_msg: BrakeCommands, *,
                 decoded: DecodedScenario | None = None) -> OutcomeColumns:
        """The records of one case from its warnings and brake commands (message order), as
        columns (:class:`~fcw_ros.core.columns.OutcomeColumns`: a sequence of records, which
        the tables and the Outcomes message are written from column by column).

        :param case: the case
        :param warnings_msg: its ``Warnings`` (for the warning times)
        :param commands_msg: its ``BrakeCommands``
        :param decoded: its decoded scenario (shared kinematics), if at hand
        :raises CaseError: when a command has no matching warning
        """
        commands = brake_commands_from_msg(commands_msg)
        n = len(commands)
        ramp = list(getattr(commands_msg, 'ramp', ()))
        jerk = list(getattr(commands_msg, 'jerk', ()))
        jerks = ([float(j) if on else None for on, j in zip(ramp, jerk, strict=True)]
                 if len(ramp) == n == len(jerk) else [None] * n)
        models = _column(commands_msg, 'reaction_model', n, 'fixed', str)
        a0s = _column(commands_msg, 'initial_deceleration', n, 0.0, float)
        # entries of a reaction distribution or with an initial deceleration (SPEC-models
        # M4, M5 assist) go to the core's bin_rows; the others are evaluated one by one
        plain = [i for i in range(n) if models[i] == 'fixed' and a0s[i] == 0.0]
        outcomes = dict(zip(plain, evaluate_commands(
            case, [commands[i][2] for i in plain], decoded=decoded,
            jerks=[jerks[i] for i in plain]), strict=True))
        has_w = python_values(getattr(commands_msg, 'has_warning_time', ()))
        t_ws = python_values(getattr(commands_msg, 'warning_time', ()))
        if len(has_w) == len(commands) == len(t_ws):   # the warning time of each command
            found = [Warning(trigger, float(t_w) if has else None, None)
                     for (_, trigger, _), has, t_w in zip(commands, has_w, t_ws, strict=True)]
        else:   # a driver that leaves them out: the warning of the same FOV and trigger
            warnings = {(fov, warning.trigger_ttc_s): warning
                        for fov, warning in warnings_from_msg(warnings_msg)}
            found = []
            for fov, trigger, _ in commands:
                warning = warnings.get((fov, trigger))
                if warning is None:
                    raise CaseError(case.case_id, 'commands',
                                    f'no warning for FOV {fov:g} deg, trigger {trigger:g} s')
                found.append(warning)
        sources = _column(commands_msg, 'brake_source', n, '', str)
        rows: list[tuple[str, ...]] = (grid_rows(commands_msg, n)
                                       if list(getattr(commands_msg, 'grid_keys', ())) else
                                       [()] * n)
        # one tuple of the record's fields per row (OutcomeRecord's order), columns at the end
        rows_out: list[tuple[Any, ...]] = []
        case_id, scenario, weight = case.case_id, case.scenario, case.weight
        i = 0
        while i < n:
            fov, trigger, command = commands[i]
            if i in outcomes:
                # SPEC-models M3: who braked, as driver_model decided (the driver where it
                # is not the AEB and there is a brake time, as OutcomeRecord has it)
                outcome, warning, brake = outcomes[i], found[i], command.brake_time_s
                rows_out.append((
                    case_id, scenario, weight, fov, warning.trigger_ttc_s, command.reaction_s,
                    outcome.outcome, outcome.reason, warning.warning_time_s, brake,
                    outcome.original_impact_speed_mps, outcome.impact_speed_mps,
                    outcome.speed_reduction_mps, 1.0,
                    'aeb' if sources[i] == 'aeb' else '' if brake is None else 'driver',
                    rows[i], 'fixed'))
                i += 1
                continue
            end = i + 1   # the bins of one combination: consecutive, same entry and model
            if models[i] != 'fixed':
                while end < n and (commands[end][:2], rows[end], models[end]) == (
                        (fov, trigger), rows[i], models[i]):
                    end += 1
            rows_out += [tuple(vars(record).values()) for record in _binned_records(
                case, fov, trigger, found[i], models[i], commands_msg, range(i, end), commands,
                jerks, a0s, sources, rows[i], decoded)]
            i = end
        return OutcomeColumns.from_lists(dict(zip(
            _RECORD_FIELDS, zip(*rows_out, strict=True) if rows_out else [()] * len(
                _RECORD_FIELDS), strict=True)))

    def in_grid_order(self, records: OutcomeColumns, commands_msg: Any) -> OutcomeColumns:
        """The records with their grid values (SPEC-models --grid axes) in the order of the
        ``grid`` parameter, sorted as the core orders them: the model axes outermost (first
        axis outermost), then FOV, trigger and reaction as the nodes produced them.

        Without a ``grid`` parameter the values keep the order of the messages' keys.

        :raises CaseError: when the commands carry keys that are not the ``grid``'s
        """
        keys = [str(k) for k in getattr(commands_msg, 'grid_keys', ())]
        if not keys:
            return records
        axes = self.p['grid']
        self.grid_keys = tuple(name for name, _ in axes) if axes else tuple(keys)
        if not axes:
            return records
        names = [name for name, _ in axes]
        if sorted(names) != sorted(keys):
            raise CaseError(str(commands_msg.case_id), 'grid_keys',
                            f'{keys} are not the grid axes {names} of this evaluator')
        at = [keys.index(name) for name in names]
        texts = [[value_text(v) for v in values] for _, values in axes]
        column = records.texts['grid_values']   # set by evaluate, in the messages' key order
        ordered = [tuple(row[i] for i in at) for row in column.values]
        rank = []
        for row in ordered:
            index = 0
            for axis, text in zip(texts, row, strict=True):
                index = index * len(axis) + axis.index(text)
            rank.append(index)
        # stable: FOV, trigger, reaction kept within a point of the axes
        order = np.argsort(np.asarray(rank, dtype=np.int64)[column.codes], kind='stable')
        placed = OutcomeColumns(records.floats, {**records.texts, 'grid_values': Coded(
            tuple(ordered), column.codes)})
        return placed.take(order)

    # ------------------------------------------------------------------ outputs

    def _note_count(self, count: int) -> None:
        if count > 0 and (self.expected_count is None or count > self.expected_count):
            self.expected_count = count

    def _start_run_if_repeated(self, index: int) -> None:
        """A scenario whose index is already done in this run: a new run starts."""
        if index in self._finished:
            self._finished.clear()
            self.expected_count = None

    def _finish(self, result: CaseResult, *, scenario: str, weight: float) -> None:
        raw = encode_outcomes(result.case_id, scenario, weight, result.records,
                              valid=result.valid, error=result.error,
                              grid_keys=self.grid_keys if result.records else (),
                              stamp=self.stamp_pair(), frame_id=self.p['frame_id'])
        self.publisher.publish(raw)
        self._record(OUTCOMES_TOPIC, raw)
        earlier = self._by_id.get(result.case_id)
        if earlier is not None:
            self.get_logger().warning(
                f'case {result.case_id!r} seen again: its new result replaces the earlier one')
            self.results.remove(earlier)
            self.replaced += 1
            self._stale_rows = self._stale_rows or bool(earlier.records)
        self._by_id[result.case_id] = result
        if self.writer is not None and result.records:
            try:
                self.writer.write(result.records)
            except OutputError as exc:   # the rows before stay; nothing more is written
                self.writer = None
                self.fail(exc)
        self.results.append(result)
        was_complete = self.complete
        self._finished.add(result.index)
        if self.on_case is not None:
            self.on_case(result)
        if self.complete and not was_complete:
            self.runs_completed += 1
            self._write_tables()
        if self.complete and not self.done.done():
            self.done.set_result(len(self.results))
            self._done_at = time.monotonic()
            if not self._settle():
                self._settle_timer = self.create_timer(0.05, self._settle)

    @property
    def recording_complete(self) -> bool:
        """True when the bag holds the detections of every valid finished case (or no bag).

        The outcome of a case needs its scenario, warnings and brake commands, so those are
        recorded by then; the detections travel on their own and may still be on the way.
        """
        if self.bag is None:
            return True
        return all(r.case_id in self._detections_seen for r in self.results if r.valid)

    def _settle(self) -> bool:
        """Complete :attr:`settled` once the recording is complete or ``linger_s`` passed."""
        if self.settled.done():
            return True
        waited = time.monotonic() - self._done_at
        if not self.recording_complete and waited < self.p['linger_s']:
            return False
        if not self.recording_complete:
            missing = [r.case_id for r in self.results
                       if r.valid and r.case_id not in self._detections_seen]
            self.get_logger().warning(
                f'finishing without the detections of {len(missing)} case(s) in the bag: '
                + ', '.join(missing[:5]))
        if self._settle_timer is not None:
            self.destroy_timer(self._settle_timer)
            self._settle_timer = None
        self.settled.set_result(len(self.results))
        return True

    @property
    def complete(self) -> bool:
        """True once every case announced by the scenarios (``count``) is done."""
        if self.expected_count is None or len(self._finished) < self.expected_count:
            return False
        return all(i in self._finished for i in range(self.expected_count))

    @property
    def pending_cases(self) -> int:
        """Cases of which some part has arrived but not all."""
        return len(self._pending)

    def records(self) -> Sequence[OutcomeRecord]:
        """The records of every case seen, in the order the cases finished (a case seen
        twice: its last result only), as columns."""
        return join_records(*(result.records for result in self.results))

    def _all_records(self, results: Sequence[CaseResult]) -> Sequence[OutcomeRecord]:
        """The preloaded records (of cases not evaluated again), then those of ``results``."""
        preloaded = [r for r in self._preloaded if r.case_id not in self._by_id]
        return join_records(preloaded, *(result.records for result in results))

    def _write_tables(self, *, final: bool = False) -> None:
        """Bring outcomes_csv up to date and write summary_csv (when a run is complete and
        on shutdown).

        outcomes_csv is rewritten whole when it holds rows of a replaced result, or, with
        ``sort_on_finish``, when a complete run finished out of order; otherwise it already
        holds every row (appended and flushed case by case).
        """
        p = self.p
        if self.writer is not None:
            order = [r.index for r in self.results]
            unsorted = p['sort_on_finish'] and self.complete and order != sorted(order)
            if self._stale_rows or unsorted:
                results = (sorted(self.results, key=lambda r: r.index)
                           if p['sort_on_finish'] and self.complete else self.results)
                self.writer.close()
                write_outcomes_csv(p['outcomes_csv'], self._all_records(results))
                self._stale_rows = False
                self.writer = None if final else OutcomeWriter(p['outcomes_csv'], append=True)
            elif final:
                self.writer.close()
        if p['summary_csv']:
            records = self._all_records(self.results)
            types: dict[str, str] = {}
            case_ids = (records.case_ids() if isinstance(records, OutcomeColumns)
                        else [record.case_id for record in records])
            for case_id in case_ids:   # in the order of outcomes_csv
                if case_id not in types:
                    types[case_id] = self.vru_types.get(
                        case_id, self._preloaded_types.get(case_id, 'cyclist'))
            write_summary_tables(p['summary_csv'], summarize_with_benefit(
                records, BenefitOptions(), vru_types=types), types)

    def close(self) -> None:
        """Finalise: close the bag, bring outcomes_csv up to date, write summary_csv.

        Idempotent; safe to call on shutdown and from a signal path.
        """
        if self._closed:
            return
        self._closed = True
        try:
            self._write_tables(final=True)
        finally:
            if self.bag is not None:
                self.bag.close()


def main(argv: Sequence[str] | None = None) -> int:
    """Run the evaluator node (``ros2 run fcw_ros evaluator [--ros-args ...]``).

    With ``shutdown_when_done`` the process exits once the run is complete (and the bag
    holds everything that belongs to it, or ``linger_s`` has passed).
    """
    def until_done(node: Any) -> Future:
        if node.p['shutdown_when_done']:
            return node.settled
        return Future()

    return run_node(EvaluatorNode, argv, interface=INTERFACE, until_done=until_done)


if __name__ == '__main__':
    raise SystemExit(main())
