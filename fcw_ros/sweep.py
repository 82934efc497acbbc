# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The ``sweep`` executable: every case through every parameter combination.

``--engine graph`` (default) composes the five nodes (case_player, sensor, fcw,
driver_model, evaluator) in this process under one executor on a fresh context, plays
every case through the whole grid and waits until every expected outcome has arrived
(or nothing has come for ``--stall-timeout`` seconds). ``--engine core`` runs the same
grid straight on the core, through the evaluation of ``python -m fcw_ros.core``
(:func:`fcw_ros.core.cli.evaluate_into`). Both write, under ``--out``:

- ``outcomes.csv`` and ``summary.csv`` (SPEC.md section 8), rows in case order then grid
  order; the two engines give byte-identical files;
- ``run.json``: data source, grid, counts, versions, timings; ``errors.txt`` (one line
  per rejected case) and ``table1.txt`` (the Table-1-like summary, also printed);
- with the graph, the MCAP bag of every /fcw topic (``bag/``, rosbag2 layout).

``UNKNOWN`` cases are classified from their trajectories first (as ``python -m
fcw_ros.core`` does; ``--no-classify`` keeps them). Bad cases are skipped and reported
(case id and field). SIGINT (or SIGTERM) stops the
run cleanly: the bag is finalised and the CSVs hold every finished case; ``--resume``
then completes the rest without recomputing finished cases (an ``outcomes.csv`` of another
grid is refused, as by ``python -m fcw_ros.core --resume``). Exit status: 0 when every
expected outcome is there, 1 when some are missing, 2 on bad arguments or input,
130 when interrupted.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
import contextlib
from dataclasses import asdict, dataclass, field
import datetime
import importlib.metadata
import json
import os
from pathlib import Path
import platform
import shlex
import shutil
import sys
import time
from typing import Any, TextIO

from fcw_ros import __version__
from fcw_ros.core.case import Case, SCENARIO_NAMES
from fcw_ros.core.cli import add_classify_arguments
from fcw_ros.core.errors import FcwError, FormatError, ParameterError
from fcw_ros.core.evaluate import OutcomeRecord, tuned_gc
from fcw_ros.core.params import PAPER_GRID, ParamGrid
from fcw_ros.core.results import (
    format_table1,
    OutcomeWriter,
    summarize,
    write_outcomes_csv,
    write_summary_csv,
)

__all__ = ['DataSet', 'SweepResult', 'execute', 'grid_from_params', 'load_data', 'main',
           'parse_args', 'prepare', 'run_core', 'run_graph', 'tuned_gc']

OUTCOMES_FILE = 'outcomes.csv'
SUMMARY_FILE = 'summary.csv'
RUN_FILE = 'run.json'
ERRORS_FILE = 'errors.txt'
TABLE_FILE = 'table1.txt'
BAG_NAME = 'bag'
EXIT_OK, EXIT_MISSING, EXIT_USAGE, EXIT_INTERRUPTED = 0, 1, 2, 130

_GRID_KEYS = {
    'sensor': ('fovs_deg', 'range_m', 'mount_x', 'mount_y', 'visibility'),
    'fcw': ('triggers_s',),
    'driver_model': ('reactions_s', 'decel_mps2'),
}


# --------------------------------------------------------------------------- progress

class Progress:
    """A plain-text progress bar with the case rate, on a stream (stderr).

    On a terminal the line is redrawn in place (at most 10 times a second); otherwise one
    line is printed per tenth of the run.

    :param total: number of cases expected
    :param stream: where to write
    :param enabled: False prints nothing
    """

    def __init__(self, total: int, *, stream: TextIO | None = None, enabled: bool = True,
                 label: str = 'cases'):
        self.total = max(int(total), 0)
        self.stream = stream or sys.stderr
        self.enabled = enabled
        self.label = label
        self.start = time.monotonic()
        self._last_draw = 0.0
        self._last_decile = -1
        self._last_done = -1
        self._tty = bool(getattr(self.stream, 'isatty', lambda: False)())

    def line(self, done: int) -> str:
        elapsed = max(time.monotonic() - self.start, 1e-9)
        frac = done / self.total if self.total else 1.0
        width = 30
        filled = round(width * min(frac, 1.0))
        return (f'[{"#" * filled}{"." * (width - filled)}] {done}/{self.total} {self.label} '
                f'{100.0 * frac:5.1f}% {done / elapsed:8.1f} {self.label}/s')

    def restart(self) -> None:
        """Count the rate from now (e.g. once the graph is ready)."""
        self.start = time.monotonic()

    def update(self, done: int, *, force: bool = False) -> None:
        if not self.enabled or (force and done == self._last_done):
            return
        self._last_done = done
        now = time.monotonic()
        if self._tty:
            if force or now - self._last_draw >= 0.1:
                self._last_draw = now
                self.stream.write('\r' + self.line(done))
                self.stream.flush()
            return
        decile = int(10 * done / self.total) if self.total else 10
        if force or decile > self._last_decile:
            self._last_decile = decile
            self.stream.write(self.line(done) + '\n')
            self.stream.flush()

    def finish(self, done: int) -> None:
        if not self.enabled:
            return
        self.update(done, force=True)
        if self._tty:
            self.stream.write('\n')
            self.stream.flush()


# --------------------------------------------------------------------------- inputs

@dataclass
class DataSet:
    """The cases of a run, where they come from, and the bad ones."""

    cases: list[Case]
    source: str
    path: str
    synthetic: bool
    errors: list[FcwError] = field(default_factory=list)
    note: str = ''
    classified: int = 0


def _bundled_bags() -> list[Path]:
    """The sample scenario bags, the paper-population sample first (the fallback data)."""
    here = Path(__file__).resolve().parent
    dirs = [here.parent / 'bags', Path(sys.prefix) / 'share' / 'fcw_ros' / 'bags']
    found: list[Path] = []
    for directory in dirs:
        if directory.is_dir():
            found.extend(sorted(directory.glob('*.mcap'),
                                key=lambda path: (path.name != 'paper_sample.mcap', path.name)))
    return found


def load_data(cases_path: str | None = None, bag_path: str | None = None) -> DataSet:
    """The cases of a run: a case file, a bag, or the project's default data.

    Default (neither given): the paper-like synthetic population of ``fcw_ros.data``
    (``ensure_default_population``) when it exists; else the first sample bag in
    ``bags/``; else 50 cases of the core's seeded test generator. Every fallback says so
    in :attr:`DataSet.note`.

    :raises FormatError: when the file cannot be read at all
    """
    from fcw_ros.nodes.case_player import load_case_source  # noqa: PLC0415

    path = cases_path or bag_path
    if path:
        result = load_case_source(path)
        synthetic = bool(result.cases) and all(_is_synthetic(c) for c in result.cases)
        label = Path(path).name
        if synthetic and 'synthetic' not in label.lower():
            label += ' (synthetic)'
        return DataSet(list(result.cases), label, str(path), synthetic, list(result.errors))
    made: Path | None = None
    try:
        from fcw_ros.data.generate import ensure_default_population  # noqa: PLC0415
    except ImportError:
        pass
    else:
        made = ensure_default_population()
    if made is not None:
        where = str(made)
        result = load_case_source(where)
        return DataSet(list(result.cases), 'synthetic paper-like population (fcw_ros.data)',
                       where, True, list(result.errors))
    bags = _bundled_bags()
    if bags:
        result = read_bag_cases(bags[0])
        return DataSet(list(result.cases), f'sample bag {bags[0].name} (synthetic)',
                       str(bags[0]), True, list(result.errors),
                       note='fcw_ros.data.ensure_default_population is not available; '
                            f'using the sample bag {bags[0]}')
    from fcw_ros.core.testing import generate_cases  # noqa: PLC0415

    cases = generate_cases(50, seed=0)
    return DataSet(cases, 'synthetic test cases (fcw_ros.core.testing, seed 0)',
                   'fcw_ros.core.testing', True,
                   note='no default population and no sample bag: using 50 generated '
                        'test cases')


def _is_synthetic(case: Case) -> bool:
    """Generated cases say so: ``meta.synthetic``, a ``SYN-`` id, or a synthetic source."""
    return (bool(case.meta.get('synthetic')) or case.case_id.startswith('SYN-')
            or 'synthetic' in str(case.meta.get('source', '')).lower())


def read_bag_cases(path: Path) -> Any:
    from fcw_ros.io.bag import read_scenarios  # noqa: PLC0415

    return read_scenarios(path)


def _duplicates(data: DataSet) -> None:
    from fcw_ros.core.errors import CaseError  # noqa: PLC0415

    seen: set[str] = set()
    kept = []
    for case in data.cases:
        if case.case_id in seen:
            data.errors.append(CaseError(case.case_id, 'case_id', 'duplicate case id; the '
                                         'later one is skipped', source=data.path))
            continue
        seen.add(case.case_id)
        kept.append(case)
    data.cases = kept


def _load_params_file(path: str) -> dict[str, dict[str, Any]]:
    """Parameters per node name from a ROS 2 parameter file (``/**`` applies to all)."""
    import yaml  # noqa: PLC0415

    try:
        raw = yaml.safe_load(Path(path).read_text(encoding='utf-8'))
    except (OSError, yaml.YAMLError) as exc:
        raise FormatError(path, f'not a readable YAML parameter file ({exc})') from None
    if not isinstance(raw, dict):
        raise FormatError(path, 'expected a mapping of node names to ros__parameters')
    wildcard: dict[str, Any] = {}
    per_node: dict[str, dict[str, Any]] = {}
    for key, section in raw.items():
        if not isinstance(section, dict) or not isinstance(section.get('ros__parameters'),
                                                           dict):
            raise FormatError(path, f'section {key!r} has no ros__parameters mapping')
        params = section['ros__parameters']
        name = str(key).strip('/')
        if name in ('**', '*'):
            wildcard.update(params)
        else:
            per_node.setdefault(name.split('/')[-1], {}).update(params)
    return {node: {**wildcard, **per_node.get(node, {})}
            for node in (*_GRID_KEYS, 'case_player', 'evaluator')}


def grid_from_params(params_file: str | None = None, *, fovs: Sequence[float] | None = None,
                     triggers: Sequence[float] | None = None,
                     reactions: Sequence[float] | None = None) -> ParamGrid:
    """The sweep grid: SPEC 7 defaults, then the parameter file, then the command line.

    :param params_file: ROS 2 parameter file with ``sensor``, ``fcw``, ``driver_model``
        (or ``/**``) sections
    :param fovs: FOV half-angles (deg) from the command line
    :param triggers: trigger TTCs (s)
    :param reactions: reaction times (s)
    :raises ParameterError: naming the bad parameter
    :raises FormatError: when the file cannot be read
    """
    values: dict[str, Any] = asdict(PAPER_GRID)
    if params_file:
        sections = _load_params_file(params_file)
        for node, keys in _GRID_KEYS.items():
            for key in keys:
                if key in sections[node]:
                    values[key] = sections[node][key]
    if fovs:
        values['fovs_deg'] = list(fovs)
    if triggers:
        values['triggers_s'] = list(triggers)
    if reactions:
        values['reactions_s'] = list(reactions)
    for key in ('range_m', 'mount_x', 'mount_y', 'decel_mps2'):
        if isinstance(values[key], bool) or not isinstance(values[key], (int, float)):
            raise ParameterError(key, f'expected a number, got {values[key]!r}')
        values[key] = float(values[key])
    return ParamGrid(**values).validate()


# --------------------------------------------------------------------------- engines

@dataclass
class SweepResult:
    """What an engine produced."""

    records: list[OutcomeRecord]
    finished_ids: set[str]
    invalid: dict[str, str] = field(default_factory=dict)
    interrupted: bool = False
    stalled: bool = False
    seconds: float = 0.0
    messages: int = 0
    bag: str | None = None


def run_core(cases: Sequence[Case], grid: ParamGrid, *, workers: int = 1,
             writer: OutcomeWriter | None = None, progress: Progress | None = None,
             stop: Callable[[], bool] = lambda: False) -> SweepResult:
    """The grid over the cases on the core, in chunks written as they finish.

    The evaluation of ``python -m fcw_ros.core``: :func:`fcw_ros.core.cli.evaluate_into`.

    :param cases: the cases
    :param grid: the grid
    :param workers: processes of :func:`~fcw_ros.core.evaluate.run_sweep`
    :param writer: outcomes.csv writer the rows of each chunk go to
    :param progress: progress bar
    :param stop: polled between chunks; True ends the run early
    """
    from fcw_ros.core.cli import evaluate_into  # noqa: PLC0415

    start = time.perf_counter()
    records, interrupted = evaluate_into(
        writer, cases, grid, workers=workers, stop=stop,
        progress=None if progress is None else progress.update)
    finished = {r.case_id for r in records}
    return SweepResult(records, finished, interrupted=interrupted,
                       seconds=time.perf_counter() - start)


def run_graph(cases: Sequence[Case], grid: ParamGrid, *, source: str = '',
              outcomes_csv: str | Path = '', append: bool = False, bag_path: str | Path = '',
              params_file: str | None = None, max_in_flight: int = 64,
              stall_timeout_s: float = 60.0, executor: str = 'events',
              progress: Progress | None = None, stop: Callable[[], bool] = lambda: False
              ) -> SweepResult:
    """The five nodes in this process under one executor; every case through the grid.

    :param cases: the cases, played in this order
    :param grid: the grid (given to sensor, fcw and driver_model as parameters)
    :param source: data source label of the scenario messages
    :param outcomes_csv: the evaluator's outcomes.csv ('' for none)
    :param append: continue ``outcomes_csv`` instead of replacing it
    :param bag_path: the evaluator's bag directory ('' records nothing)
    :param params_file: ROS 2 parameter file loaded by every node (the grid values above win)
    :param max_in_flight: cases published without an outcome yet
    :param stall_timeout_s: give up when no outcome arrives for this long
    :param executor: ``'events'`` (rclpy's EventsExecutor) or ``'single'``
    :param progress: progress bar
    :param stop: polled between callbacks; True ends the run early (SIGINT)
    """
    import rclpy  # noqa: PLC0415
    from rclpy.context import Context  # noqa: PLC0415
    from rclpy.executors import SingleThreadedExecutor  # noqa: PLC0415
    from rclpy.parameter import Parameter  # noqa: PLC0415
    from rclpy.signals import SignalHandlerOptions  # noqa: PLC0415

    from fcw_ros.nodes.case_player import CasePlayerNode  # noqa: PLC0415
    from fcw_ros.nodes.driver_model import DriverModelNode  # noqa: PLC0415
    from fcw_ros.nodes.evaluator import CaseResult, EvaluatorNode  # noqa: PLC0415
    from fcw_ros.nodes.fcw import FcwNode  # noqa: PLC0415
    from fcw_ros.nodes.sensor import SensorNode  # noqa: PLC0415

    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    depth = max(len(cases), max_in_flight, 1) + 8

    def params(**values: Any) -> list[Any]:
        return [Parameter(k, value=v) for k, v in values.items()]

    args = ['--ros-args', '--params-file', str(params_file)] if params_file else None
    context = Context()
    rclpy.init(args=args, context=context, signal_handler_options=SignalHandlerOptions.NO)
    nodes: list[Any] = []
    spinner: Any = None
    start = time.perf_counter()
    last_news = [time.monotonic()]
    invalid: dict[str, str] = {}
    finished: set[str] = set()

    def on_case(result: CaseResult) -> None:
        finished.add(result.case_id)
        if not result.valid:
            invalid[result.case_id] = result.error
        last_news[0] = time.monotonic()
        if progress is not None:
            progress.update(len(finished))

    interrupted = stalled = False
    gc_settings = tuned_gc()
    gc_settings.__enter__()
    try:
        evaluator = EvaluatorNode(context=context, on_case=on_case, parameter_overrides=params(
            outcomes_csv=str(outcomes_csv), append=append, bag_path=str(bag_path),
            sort_on_finish=False, summary_csv='', qos_depth=depth))
        nodes.append(evaluator)
        driver = DriverModelNode(context=context, parameter_overrides=params(
            reactions_s=list(grid.reactions_s), decel_mps2=grid.decel_mps2, qos_depth=depth))
        nodes.append(driver)
        fcw = FcwNode(context=context, parameter_overrides=params(
            triggers_s=list(grid.triggers_s), qos_depth=depth))
        nodes.append(fcw)
        sensor = SensorNode(context=context, parameter_overrides=params(
            fovs_deg=list(grid.fovs_deg), range_m=grid.range_m, mount_x=grid.mount_x,
            mount_y=grid.mount_y, visibility=grid.visibility, qos_depth=depth))
        nodes.append(sensor)
        player = CasePlayerNode(context=context, parameter_overrides=params(
            max_in_flight=max_in_flight, qos_depth=depth, cases_file='', bag_file=''))
        nodes.append(player)
        if executor == 'events':
            from rclpy.experimental import EventsExecutor  # noqa: PLC0415
            spinner = EventsExecutor(context=context)
        else:
            spinner = SingleThreadedExecutor(context=context)
        for node in nodes:
            spinner.add_node(node)
        def ready() -> bool:
            ok = (player.publisher.get_subscription_count() >= 3
                  and sensor.publisher.get_subscription_count() >= 2
                  and fcw.publisher.get_subscription_count() >= 2
                  and driver.publisher.get_subscription_count() >= 1
                  and evaluator.publisher.get_subscription_count() >= 1)
            if ok and progress is not None and player.published == 0:
                progress.restart()
            return ok

        player.play(cases, source=source, ready=ready)
        last_news[0] = time.monotonic()
        while len(finished) < len(cases):
            if stop():
                interrupted = True
                break
            if time.monotonic() - last_news[0] > stall_timeout_s:
                stalled = True
                break
            spinner.spin_once(timeout_sec=0.1)
        if not interrupted and not stalled:
            # the detections of the last cases may still be on their way to the bag
            settle_until = time.monotonic() + 2.0
            while not evaluator.recording_complete and time.monotonic() < settle_until:
                spinner.spin_once(timeout_sec=0.05)
    finally:
        gc_settings.__exit__(None, None, None)
        for node in nodes:
            close = getattr(node, 'close', None)
            if callable(close):
                close()
        messages = 0
        if nodes:
            ev = nodes[0]
            messages = sum(ev.bag.counts.values()) if ev.bag is not None else 0
        records = nodes[0].records() if nodes else []
        if spinner is not None:
            for node in nodes:
                spinner.remove_node(node)
        for node in nodes:
            node.destroy_node()
        if spinner is not None:
            spinner.shutdown(timeout_sec=1.0)
        rclpy.try_shutdown(context=context)
    return SweepResult(records, finished, invalid, interrupted, stalled,
                       time.perf_counter() - start, messages,
                       str(bag_path) if bag_path else None)


# --------------------------------------------------------------------------- outputs

def _versions() -> dict[str, str]:
    out = {'fcw_ros': __version__, 'python': platform.python_version()}
    for dist in ('numpy', 'shapely', 'rosbags', 'mcap', 'rclpy', 'ros-jazzy-rclpy'):
        with contextlib.suppress(importlib.metadata.PackageNotFoundError):
            out[dist] = importlib.metadata.version(dist)
    return out


def _label(group: str) -> str:
    return group if group == 'ALL' else f'{group} ({SCENARIO_NAMES.get(group, group)})'


def _next_bag(out_dir: Path, resume: bool) -> Path:
    if not resume:
        return out_dir / BAG_NAME
    n = 2
    while (out_dir / f'{BAG_NAME}_{n}').exists():
        n += 1
    return out_dir / f'{BAG_NAME}_{n}'


def _prepare_fresh(out_dir: Path) -> None:
    """Remove the outputs of an earlier run in ``out_dir`` (only files the sweep writes)."""
    for name in (OUTCOMES_FILE, SUMMARY_FILE, RUN_FILE, ERRORS_FILE, TABLE_FILE):
        (out_dir / name).unlink(missing_ok=True)
    for bag in [out_dir / BAG_NAME, *out_dir.glob(f'{BAG_NAME}_*')]:
        if (bag.is_dir() and (bag / 'metadata.yaml').exists()) or (
                bag.is_dir() and any(bag.glob('*.mcap'))):
            shutil.rmtree(bag)


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    parser = argparse.ArgumentParser(
        prog='sweep', description='Replay every case with a forward collision warning over a '
        'parameter grid (FOV x trigger TTC x reaction time), through the ROS 2 node graph '
        'or straight on the core, and write outcomes.csv, summary.csv, run.json and an MCAP '
        'bag.')
    data = parser.add_mutually_exclusive_group()
    data.add_argument('--cases', metavar='FILE',
                      help='fcw-case/1 file (.jsonl, .jsonl.gz) or a bag of scenarios')
    data.add_argument('--bag', metavar='FILE',
                      help='bag (rosbag2 directory or .mcap) with a /fcw/scenario topic')
    parser.add_argument('--out', metavar='DIR', default='sweep_out',
                        help='output directory (default: %(default)s)')
    parser.add_argument('--fov', type=float, nargs='+', metavar='DEG',
                        help='FOV half-angles (default: 30 50 70)')
    parser.add_argument('--trigger', type=float, nargs='+', metavar='S',
                        help='trigger TTCs (default: 1.7 2.0 2.3 2.6)')
    parser.add_argument('--reaction', type=float, nargs='+', metavar='S',
                        help='driver reaction times (default: 0.6 0.9 1.2)')
    parser.add_argument('--params-file', metavar='FILE',
                        help='ROS 2 parameter file (e.g. config/sweep.yaml); --fov/--trigger/'
                             '--reaction override it')
    parser.add_argument('--engine', choices=('graph', 'core'), default='graph',
                        help='the ROS 2 node graph (default) or the core library only')
    parser.add_argument('--resume', action='store_true',
                        help='keep the finished cases of DIR/outcomes.csv, run the rest')
    parser.add_argument('--workers', type=int, default=1, metavar='N',
                        help='processes for --engine core (default: 1)')
    parser.add_argument('--report', action='store_true',
                        help='write the report (figures, report.md, report.html) into DIR')
    parser.add_argument('--record-scenes', type=int, default=0, metavar='N',
                        help='write a viewer bag (DIR/scenes) of the first N cases at the '
                             'best combination')
    parser.add_argument('--no-bag', action='store_true',
                        help='graph engine: do not record the MCAP bag')
    parser.add_argument('--max-in-flight', type=int, default=64, metavar='N',
                        help='graph engine: cases in the graph at once (default: %(default)s)')
    parser.add_argument('--stall-timeout', type=float, default=60.0, metavar='S',
                        help='graph engine: give up when no outcome comes for S seconds')
    parser.add_argument('--executor', choices=('events', 'single'), default='events',
                        help='graph engine: rclpy executor (default: %(default)s)')
    add_classify_arguments(parser)
    parser.add_argument('--quiet', action='store_true', help='no progress bar, no table')
    args = parser.parse_args(argv)
    if args.workers < 1:
        parser.error('--workers must be >= 1')
    if args.max_in_flight < 0:
        parser.error('--max-in-flight must be >= 0')
    if args.record_scenes < 0:
        parser.error('--record-scenes must be >= 0')
    return args


def _canonical(records: Sequence[OutcomeRecord], order: Sequence[str]) -> list[OutcomeRecord]:
    """Records in case order (stable: grid order within a case)."""
    rank = {case_id: i for i, case_id in enumerate(order)}
    return sorted(records, key=lambda r: rank.get(r.case_id, len(rank)))


def main(argv: Sequence[str] | None = None) -> int:
    """Run a sweep; see ``sweep --help``."""
    try:
        return _main(argv)
    except KeyboardInterrupt:   # before the run started (loading): nothing to finalise
        print('sweep: interrupted', file=sys.stderr)
        return EXIT_INTERRUPTED


def _say(args: argparse.Namespace) -> Callable[[str], None]:
    return (lambda text: None) if args.quiet else (lambda text: print(text, file=sys.stderr))


def prepare(args: argparse.Namespace) -> tuple[DataSet, ParamGrid, dict[str, float]]:
    """What a run needs before it starts: the grid and the cases (loaded, duplicates left
    out, ``UNKNOWN`` ones classified unless ``--no-classify``).

    :param args: from :func:`parse_args`
    :returns: the data, the grid, and the timings so far (``load_s``)
    :raises FcwError: bad grid parameters or unreadable input
    """
    say = _say(args)
    t0 = time.perf_counter()
    grid = grid_from_params(args.params_file, fovs=args.fov, triggers=args.trigger,
                            reactions=args.reaction)
    data = load_data(args.cases, args.bag)
    _duplicates(data)
    n_unknown = sum(1 for c in data.cases if c.scenario == 'UNKNOWN')
    data.classified = 0
    if n_unknown and not args.no_classify:
        from fcw_ros.core.cli import apply_classifier, default_classifier  # noqa: PLC0415

        data.cases = apply_classifier(data.cases, default_classifier(args.traffic))
        data.classified = n_unknown
        say(f'classified {n_unknown} UNKNOWN case(s) from their trajectories '
            f'({args.traffic}-hand traffic)')
    return data, grid, {'load_s': time.perf_counter() - t0}


def _main(argv: Sequence[str] | None) -> int:
    args = parse_args(argv)
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    try:
        data, grid, timings = prepare(args)
    except FcwError as exc:
        print(f'sweep: error: {exc}', file=sys.stderr)
        return EXIT_USAGE
    return execute(args, data, grid, timings=timings, argv=argv)


def execute(args: argparse.Namespace, data: DataSet, grid: ParamGrid, *,
            timings: dict[str, float] | None = None,
            argv: Sequence[str] | None = None) -> int:
    """Everything a sweep does after loading: run the engine, write every output file.

    :param args: from :func:`parse_args`
    :param data: from :func:`prepare` (not changed)
    :param grid: from :func:`prepare`
    :param timings: timings so far, recorded in ``run.json``
    :param argv: the command line, recorded in ``run.json`` (default ``sys.argv[1:]``)
    :returns: the exit status
    """
    from fcw_ros.core.cli import resume_records, write_errors  # noqa: PLC0415
    from fcw_ros.nodes.common import StopFlag  # noqa: PLC0415 (keeps --help free of rclpy)

    out_dir = Path(args.out)
    say = _say(args)
    timings = dict(timings or {})
    if data.note:
        say(f'note: {data.note}')
    for error in data.errors:
        print(f'sweep: skipped bad case: {error}', file=sys.stderr)
    if not data.cases:
        print('sweep: error: no valid case to run', file=sys.stderr)
        return EXIT_USAGE
    out_dir.mkdir(parents=True, exist_ok=True)
    if not args.resume:
        _prepare_fresh(out_dir)
    write_errors(out_dir / ERRORS_FILE, data.errors)
    outcomes_path = out_dir / OUTCOMES_FILE
    order = [c.case_id for c in data.cases]
    kept: list[OutcomeRecord] = []
    if args.resume and outcomes_path.exists():
        try:   # the core CLI's resume: complete cases of this grid; another grid is refused
            kept = _canonical(resume_records(outcomes_path, data.cases, grid), order)
        except FcwError as exc:
            print(f'sweep: error: cannot resume: {exc}', file=sys.stderr)
            return EXIT_USAGE
        write_outcomes_csv(outcomes_path, kept)
    done_before = {r.case_id for r in kept}
    if args.resume:
        say(f'resume: {len(done_before)} finished case(s) kept, '
            f'{len(data.cases) - len(done_before)} to run')
    todo = [c for c in data.cases if c.case_id not in done_before]
    expected = len(data.cases)
    progress = Progress(len(todo), enabled=not args.quiet)
    stop = StopFlag()
    t1 = time.perf_counter()
    try:
        if args.engine == 'core':
            with OutcomeWriter(outcomes_path, append=True) as writer:
                result = run_core(todo, grid, workers=args.workers, writer=writer,
                                  progress=progress, stop=stop.is_set)
        else:
            bag = '' if args.no_bag else str(_next_bag(out_dir, args.resume))
            result = run_graph(todo, grid, source=data.source, outcomes_csv=outcomes_path,
                               append=True, bag_path=bag, params_file=args.params_file,
                               max_in_flight=args.max_in_flight,
                               stall_timeout_s=args.stall_timeout, executor=args.executor,
                               progress=progress, stop=stop.is_set)
    except FcwError as exc:
        print(f'\nsweep: error: {exc}', file=sys.stderr)
        return EXIT_USAGE
    finally:
        stop.restore()
    progress.finish(len(result.finished_ids))
    timings['run_s'] = time.perf_counter() - t1
    t2 = time.perf_counter()
    records = _canonical([*kept, *result.records], order)
    written = [r.case_id for r in kept] + [r.case_id for r in result.records]
    if written != [r.case_id for r in records]:
        write_outcomes_csv(outcomes_path, records)
    rows = summarize(records)
    write_summary_csv(out_dir / SUMMARY_FILE, rows)
    timings['write_s'] = time.perf_counter() - t2
    finished = done_before | result.finished_ids
    missing = [case_id for case_id in order if case_id not in finished]
    invalid = dict(result.invalid)
    for case_id, reason in invalid.items():
        print(f'sweep: invalid case {case_id}: {reason}', file=sys.stderr)
    run_info = {
        'source': data.source,
        'synthetic': data.synthetic,
        'cases_file': data.path,
        'n_cases': expected,
        'engine': args.engine,
        'grid': {**asdict(grid), 'combinations': len(grid)},
        'counts': {
            'cases': expected, 'resumed': len(done_before), 'run': len(todo),
            'finished': len(finished), 'invalid': len(invalid), 'missing': len(missing),
            'bad_input': len(data.errors), 'records': len(records),
            'simulations_expected': (expected - len(invalid)) * len(grid),
            'messages_recorded': result.messages,
        },
        'bad_cases': [str(e) for e in data.errors],
        'n_rejected': len(data.errors),
        'classified_unknown': data.classified,
        'invalid_cases': invalid,
        'missing_cases': missing[:1000],
        'interrupted': result.interrupted,
        'stalled': result.stalled,
        'bag': result.bag,
        'timings': {**timings, 'engine_s': result.seconds,
                    'cases_per_s': len(result.finished_ids) / result.seconds
                    if result.seconds > 0 else None},
        'versions': _versions(),
        'created': datetime.datetime.now(datetime.UTC).isoformat(timespec='seconds'),
        'command': shlex.join(['sweep', *(sys.argv[1:] if argv is None else argv)]),
        'note': data.note,
    }
    (out_dir / RUN_FILE).write_text(json.dumps(run_info, indent=2, allow_nan=False) + '\n',
                                    encoding='utf-8')
    table = format_table1(rows, label=_label) if rows else ''
    (out_dir / TABLE_FILE).write_text(table, encoding='utf-8')
    if not args.quiet and rows:
        print(f'\n{data.source}: {expected} cases x {len(grid)} combinations '
              f'({args.engine}, {result.seconds:.2f} s)\n')
        print(table)
    if result.interrupted:
        print(f'sweep: interrupted; {len(finished)}/{expected} cases finished, written to '
              f'{out_dir} (rerun with --resume to complete)', file=sys.stderr)
        return EXIT_INTERRUPTED
    if missing:
        print(f'sweep: error: {len(missing)} case(s) without outcomes'
              + (' (stalled)' if result.stalled else '') + ': '
              + ', '.join(missing[:10]) + (' ...' if len(missing) > 10 else ''),
              file=sys.stderr)
        return EXIT_MISSING
    code = EXIT_OK
    if args.report:
        code = max(code, _report(out_dir, data.source))
    if args.record_scenes:
        code = max(code, _scenes(out_dir, data.cases[:args.record_scenes], grid, rows))
    return code


def _report(out_dir: Path, source: str) -> int:
    try:
        from fcw_ros.report.report import write_report  # noqa: PLC0415
    except ImportError as exc:
        print(f'sweep: --report needs fcw_ros.report ({exc})', file=sys.stderr)
        return EXIT_USAGE
    files = write_report(out_dir, source=source)
    print(f'report: {getattr(files, "markdown", None) or out_dir}', file=sys.stderr)
    return EXIT_OK


def _scenes(out_dir: Path, cases: Sequence[Case], grid: ParamGrid, rows: Sequence[Any]) -> int:
    try:
        from fcw_ros.report.scenes import write_scene_bag  # noqa: PLC0415
    except ImportError as exc:
        print(f'sweep: --record-scenes needs fcw_ros.report.scenes ({exc})', file=sys.stderr)
        return EXIT_USAGE
    from fcw_ros.core.results import best_combinations  # noqa: PLC0415

    best = best_combinations(rows).get('ALL')
    combination = ((best.fov_deg, best.trigger_ttc_s, best.reaction_s) if best is not None
                   else grid.combinations()[0])
    path = out_dir / 'scenes'
    write_scene_bag(path, cases, combination, grid=grid, overwrite=True)
    print(f'scenes: {len(cases)} case(s) at FOV {combination[0]:g} deg, trigger '
          f'{combination[1]:g} s, DR {combination[2]:g} s -> {path}', file=sys.stderr)
    return EXIT_OK


if __name__ == '__main__':
    raise SystemExit(main())
