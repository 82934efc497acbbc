# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The ``graph`` engine: the five ROS 2 nodes composed in one process under one executor
(or one such graph per worker process, :mod:`fcw_ros.engines.graph_workers`).

:func:`run_graph` creates case_player, sensor, fcw, driver_model and evaluator on a fresh
context, plays every case through the whole grid and waits until every expected outcome
has arrived (or nothing has come for ``stall_timeout_s``); :class:`GraphEngine` is it
behind the engine protocol. rclpy and the nodes are imported when a graph runs.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
import contextlib
from dataclasses import dataclass
import os
from pathlib import Path
import time
from typing import Any

from fcw_ros.core.case import Case
from fcw_ros.core.columns import join_records
from fcw_ros.core.errors import OutputError
from fcw_ros.core.evaluate import OutcomeRecord, tuned_gc
from fcw_ros.core.params import ParamGrid
from fcw_ros.engines.base import EngineResult, Job, ProgressFn, RecordSink, StopFn
from fcw_ros.io.params_file import load_params_file

__all__ = ['GraphEngine', 'check_params_file', 'graph_depth', 'run_graph']

def _stage_of(key: str) -> str:
    """The node that takes a SPEC-models key: ``sensor.*`` the sensor, ``fcw.*``, ``system``
    and ``aeb.*`` the fcw node, ``driver.*`` and ``brake.*`` driver_model."""
    head = key.split('.', 1)[0]
    return {'sensor': 'sensor', 'fcw': 'fcw', 'system': 'fcw', 'aeb': 'fcw',
            'driver': 'driver_model', 'brake': 'driver_model'}[head]


#: The keys of the paper's own settings: given to their node whatever their value (they
#: win over a params file, as the grid's lists do); the others only away from the default.
_ALWAYS_GIVEN = frozenset({'sensor.range_m', 'sensor.mount_x', 'sensor.mount_y',
                           'sensor.visibility', 'brake.decel_mps2'})


def _model_keys(grid: ParamGrid) -> dict[str, Any]:
    """The SPEC-models keys of ``grid`` for the nodes: those of :data:`_ALWAYS_GIVEN` and
    the others set away from their defaults.

    The model axes (``--grid KEY=...``) go to every node as its ``grid`` parameter. The
    nodes refuse an invalid value, naming the key (a ParameterError before anything is
    played).
    """
    from fcw_ros.core.models import PAPER, value_text  # noqa: PLC0415

    defaults = PAPER.as_dict()
    keys: dict[str, Any] = {key: value for key, value in grid.base.items()
                            if key in _ALWAYS_GIVEN or value != defaults[key]}
    if grid.axes:   # the same text for every node (GRID_PARAM)
        keys['grid'] = ';'.join(f'{name}=' + ','.join(value_text(v) for v in values)
                                for name, values in grid.axes)
    return keys


@dataclass
class GraphEngine:
    """The ``graph`` engine: options of :func:`run_graph` (see there).

    :param workers: worker processes, each with its own graph over a share of the cases
        (:mod:`fcw_ros.engines.graph_workers`); None: one per core, fewer when there are
        not :data:`~fcw_ros.engines.graph_workers.MIN_SHARD_CASES` cases for each; 1: the
        graph in this process
    """

    source: str = ''
    bag_path: str = ''
    params_file: str | None = None
    max_in_flight: int = 64
    stall_timeout_s: float = 60.0
    executor: str = 'events'
    workers: int | None = 1
    name: str = 'graph'

    def run(self, job: Job, sink: RecordSink | None, *, progress: ProgressFn | None = None,
            stop: StopFn | None = None) -> EngineResult:
        from fcw_ros.engines.graph_workers import graph_workers  # noqa: PLC0415

        # the keys of job.grid go to the nodes (as their parameters)
        workers = graph_workers(self.workers, len(job.cases))
        if workers > 1:
            from fcw_ros.engines.graph_workers import run_graph_workers  # noqa: PLC0415

            return run_graph_workers(
                job.cases, job.grid, workers=workers, source=self.source, sink=sink,
                bag_path=self.bag_path, params_file=self.params_file,
                max_in_flight=self.max_in_flight, stall_timeout_s=self.stall_timeout_s,
                executor=self.executor, progress=progress, stop=stop or (lambda: False),
                keep=job.keep_records)
        return run_graph(job.cases, job.grid, source=self.source, sink=sink,
                         bag_path=self.bag_path, params_file=self.params_file,
                         max_in_flight=self.max_in_flight,
                         stall_timeout_s=self.stall_timeout_s, executor=self.executor,
                         progress=progress, stop=stop or (lambda: False))


def run_graph(cases: Sequence[Case], grid: ParamGrid, *, source: str = '',
              sink: RecordSink | None = None, bag_path: str | Path = '',
              params_file: str | None = None, max_in_flight: int = 64,
              stall_timeout_s: float = 60.0, executor: str = 'events',
              progress: ProgressFn | None = None, stop: StopFn = lambda: False,
              share: tuple[int, int] | None = None) -> EngineResult:
    """The five nodes in this process under one executor; every case through the grid.

    :param cases: the cases, played in this order
    :param grid: the grid (given to sensor, fcw and driver_model as parameters)
    :param source: data source label of the scenario messages
    :param sink: gets the records of each case as the evaluator finishes it
    :param bag_path: the evaluator's bag directory ('' records nothing)
    :param params_file: ROS 2 parameter file loaded by every node (the grid values above win)
    :param max_in_flight: cases published without an outcome yet
    :param stall_timeout_s: give up when no outcome arrives for this long
    :param executor: ``'events'`` (rclpy's EventsExecutor) or ``'single'``
    :param progress: called with the number of cases finished so far
    :param stop: polled between callbacks; True ends the run early (SIGINT)
    :param share: (index of the first case, cases of the whole run) when ``cases`` are one
        worker's share of a larger run (:mod:`fcw_ros.engines.graph_workers`): the scenario
        messages then carry the run's indices and count, and every topic the run's history
        depth, as in one graph of the whole run (the bag records both in each file)
    """
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    if params_file:   # every value of it, also those set here below (qos_depth): refused if bad
        check_params_file(str(params_file))
    collected = _Collected(sink, progress)
    start = time.perf_counter()
    with contextlib.ExitStack() as stack:
        stack.enter_context(tuned_gc())
        graph = _NodeGraph(stack, grid, collected.on_case, bag_path=str(bag_path),
                           params_file=params_file, max_in_flight=max_in_flight,
                           depth=graph_depth(share[1] if share else len(cases),
                                             max_in_flight),
                           executor=executor)
        try:
            interrupted, stalled = graph.play(cases, source, collected, share=share, stop=stop,
                                              stall_timeout_s=stall_timeout_s,
                                              progress=progress)
        finally:   # the finished cases written whatever ended the run
            collected.flush()
        if collected.write_failed is not None:
            raise collected.write_failed
        graph.close()   # the bag finalised before its count is read
        records, messages = graph.evaluator.records(), graph.messages_recorded()
    return EngineResult(records, collected.finished, collected.invalid, interrupted, stalled,
                        time.perf_counter() - start, messages,
                        str(bag_path) if bag_path else None)


def graph_depth(n_cases: int, max_in_flight: int) -> int:
    """The history depth of the graph's topics: room for every case of the run (the player
    publishes at most ``max_in_flight`` ahead, but a slow subscriber must lose nothing)."""
    return max(n_cases, max_in_flight, 1) + 8


#: Finished cases whose records reach the sink in one write (the core engine writes a task
#: of up to 256 cases at a time): outcomes.csv is formatted column by column per write, so a
#: write per case cost more than the formatting of the rows.
WRITE_CASES = 64


class _Collected:
    """What the evaluator has finished: case ids, invalid cases, records into the sink.

    The records of finished cases go to the sink :data:`WRITE_CASES` cases at a time and
    when the run ends (:meth:`flush`: finished, interrupted or stalled), so an interrupted
    run keeps every finished case. A write error (a full disk) is kept and raised out of
    the spin loop, not inside the executor's callback.
    """

    def __init__(self, sink: RecordSink | None, progress: ProgressFn | None):
        self.sink = sink
        self.progress = progress
        self.finished: set[str] = set()
        self.invalid: dict[str, str] = {}
        self.write_failed: OutputError | None = None
        self.last_news = time.monotonic()
        self._unwritten: list[Sequence[OutcomeRecord]] = []
        self._target: tuple[int, Any] | None = None

    def when_finished(self, n_cases: int, future: Any) -> None:
        """Complete ``future`` once ``n_cases`` cases are finished or a write failed."""
        self._target = (n_cases, future)

    def on_case(self, result: Any) -> None:
        """The evaluator's callback (a :class:`fcw_ros.nodes.evaluator.CaseResult`)."""
        self.finished.add(result.case_id)
        if not result.valid:
            self.invalid[result.case_id] = result.error
        self.last_news = time.monotonic()
        if self.sink is not None and result.records and self.write_failed is None:
            self._unwritten.append(result.records)
            if len(self._unwritten) >= WRITE_CASES:
                self.flush()
        if self.progress is not None:
            self.progress(len(self.finished))
        if self._target is not None:
            n_cases, future = self._target
            if (len(self.finished) >= n_cases or self.write_failed is not None) \
                    and not future.done():
                future.set_result(True)

    def flush(self) -> None:
        """Write the records not written yet (one write; a failure is kept)."""
        parts, self._unwritten = self._unwritten, []
        if self.sink is None or not parts or self.write_failed is not None:
            return
        try:
            self.sink.write(join_records(*parts))
        except OutputError as exc:
            self.write_failed = exc


class _NodeGraph:
    """The five nodes on a fresh context under one executor, each by its role.

    Every resource is registered on ``stack`` as it is made, so leaving the stack (after a
    run or on an error) undoes what was done, in reverse: nodes closed, taken off the
    executor and destroyed, the executor shut down, the context shut down.
    """

    def __init__(self, stack: contextlib.ExitStack, grid: ParamGrid,
                 on_case: Callable[[Any], None], *, bag_path: str, params_file: str | None,
                 max_in_flight: int, depth: int, executor: str):
        import rclpy  # noqa: PLC0415
        from rclpy.context import Context  # noqa: PLC0415
        from rclpy.executors import SingleThreadedExecutor  # noqa: PLC0415
        from rclpy.parameter import Parameter  # noqa: PLC0415
        from rclpy.signals import SignalHandlerOptions  # noqa: PLC0415

        from fcw_ros.nodes.case_player import CasePlayerNode  # noqa: PLC0415
        from fcw_ros.nodes.driver_model import DriverModelNode  # noqa: PLC0415
        from fcw_ros.nodes.evaluator import EvaluatorNode  # noqa: PLC0415
        from fcw_ros.nodes.fcw import FcwNode  # noqa: PLC0415
        from fcw_ros.nodes.sensor import SensorNode  # noqa: PLC0415

        keys = _model_keys(grid)

        def params(**values: Any) -> list[Any]:
            return [Parameter(k, value=v) for k, v in values.items()]

        def model_params(node: str) -> list[Any]:
            return [Parameter(k, value=v) for k, v in keys.items()
                    if k == 'grid' or _stage_of(k) == node]

        args = ['--ros-args', '--params-file', str(params_file)] if params_file else None
        context = Context()
        rclpy.init(args=args, context=context, signal_handler_options=SignalHandlerOptions.NO)
        stack.callback(rclpy.try_shutdown, context=context)
        if executor == 'events':
            from rclpy.experimental import EventsExecutor  # noqa: PLC0415
            self.executor: Any = EventsExecutor(context=context)
        else:
            self.executor = SingleThreadedExecutor(context=context)
        stack.callback(self.executor.shutdown, timeout_sec=1.0)
        self._stack = stack
        self._nodes: list[Any] = []
        self.evaluator = self._add(EvaluatorNode(
            context=context, on_case=on_case, parameter_overrides=params(
                outcomes_csv='', append=False, bag_path=bag_path, sort_on_finish=False,
                summary_csv='', qos_depth=depth)
            + [Parameter('grid', value=keys[name]) for name in keys if name == 'grid']))
        self.driver = self._add(DriverModelNode(context=context, parameter_overrides=params(
            reactions_s=list(grid.reactions_s), qos_depth=depth)
            + model_params('driver_model')))
        self.fcw = self._add(FcwNode(context=context, parameter_overrides=params(
            triggers_s=list(grid.triggers_s), qos_depth=depth) + model_params('fcw')
            # the AEB's a_max of the brake threat number (SPEC-models-2 M10)
            + [Parameter('brake.decel_mps2', value=grid.base.brake_decel_mps2)]))
        self.sensor = self._add(SensorNode(context=context, parameter_overrides=params(
            fovs_deg=list(grid.fovs_deg), qos_depth=depth) + model_params('sensor')))
        self.player = self._add(CasePlayerNode(context=context, parameter_overrides=params(
            max_in_flight=max_in_flight, qos_depth=depth, cases_file='', bag_file='')))
        stack.callback(self.close)   # runs first: the bag and tables finalised

    def _add(self, node: Any) -> Any:
        """Put a node on the executor; leaving the stack takes it off and destroys it."""
        self._stack.callback(node.destroy_node)
        self.executor.add_node(node)
        self._stack.callback(self.executor.remove_node, node)
        self._nodes.append(node)
        return node

    def close(self) -> None:
        """Close every node that has something to finalise (idempotent)."""
        for node in self._nodes:
            close = getattr(node, 'close', None)
            if callable(close):
                close()

    def messages_recorded(self) -> int:
        bag = self.evaluator.bag
        return sum(bag.counts.values()) if bag is not None else 0

    def ready(self) -> bool:
        """Every publisher matched by the nodes downstream of it."""
        return (self.player.publisher.get_subscription_count() >= 4
                and self.sensor.publisher.get_subscription_count() >= 2
                and self.fcw.publisher.get_subscription_count() >= 2
                and self.driver.publisher.get_subscription_count() >= 1
                and self.evaluator.publisher.get_subscription_count() >= 1)

    def play(self, cases: Sequence[Case], source: str, collected: _Collected, *,
             share: tuple[int, int] | None,
             stop: StopFn, stall_timeout_s: float,
             progress: ProgressFn | None) -> tuple[bool, bool]:
        """Play the cases and spin until each has its outcome, ``stop`` or a stall.

        The executor spins until every case is finished (``spin_until_future_complete``:
        the events are dispatched in the executor, not one ``spin_once`` call from Python
        each, which cost 0.2-0.3 s of a default sweep's 4.4 s), returning every 0.1 s at
        most so that ``stop``, a node's fatal error and a stall are seen within 0.1 s (a
        failed write at once: it completes the future too).

        :returns: (interrupted, stalled)
        :raises OutputError: a write failed (what was written stays)
        """
        def ready() -> bool:
            ok = self.ready()
            if ok and self.player.published == 0:
                restart = getattr(progress, 'restart', None)
                if callable(restart):
                    restart()
            return ok

        from rclpy.task import Future  # noqa: PLC0415

        first, count = share if share is not None else (0, None)
        all_done = Future()
        collected.when_finished(len(cases), all_done)
        self.player.play(cases, source=source, ready=ready, first_index=first, count=count)
        collected.last_news = time.monotonic()
        while len(collected.finished) < len(cases):
            failure = collected.write_failed or self.evaluator.fatal
            if failure is not None:
                raise failure   # a full disk: what was written stays (the error says what)
            if stop():
                return True, False
            if time.monotonic() - collected.last_news > stall_timeout_s:
                return False, True
            self.executor.spin_until_future_complete(all_done, timeout_sec=0.1)
        # the detections of the last cases may still be on their way to the bag
        settle_until = time.monotonic() + 2.0
        while not self.evaluator.recording_complete and time.monotonic() < settle_until:
            self.executor.spin_once(timeout_sec=0.05)
        return False, False


def check_params_file(path: str) -> None:
    """Each node section of a params file validated with that node's parameter table.

    Called by ``sweep`` for every engine (a bad node value is refused even where the
    engine does not run that node) and by the graph composition.

    :raises ParameterError: a value outside its node's descriptor
    """
    from fcw_ros.nodes.case_player import PLAYER_PARAMS  # noqa: PLC0415
    from fcw_ros.nodes.driver_model import DRIVER_PARAMS  # noqa: PLC0415
    from fcw_ros.nodes.evaluator import EVALUATOR_PARAMS  # noqa: PLC0415
    from fcw_ros.nodes.fcw import FCW_PARAMS  # noqa: PLC0415
    from fcw_ros.nodes.parameters import check_param_values  # noqa: PLC0415
    from fcw_ros.nodes.sensor import SENSOR_PARAMS  # noqa: PLC0415

    sections = load_params_file(path)
    for node, table in (('sensor', SENSOR_PARAMS), ('fcw', FCW_PARAMS),
                        ('driver_model', DRIVER_PARAMS), ('case_player', PLAYER_PARAMS),
                        ('evaluator', EVALUATOR_PARAMS)):
        check_param_values(node, table, sections.get(node, {}))
