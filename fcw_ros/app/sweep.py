# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The ``sweep`` executable: every case through every parameter combination.

The command line of a sweep: it loads the cases (:mod:`fcw_ros.app.loading`), builds the grid
(:mod:`fcw_ros.app.params_file`), picks an engine (:mod:`fcw_ros.engines`) and the outcome
writer (:mod:`fcw_ros.app.layout`), shows progress (:mod:`fcw_ros.app.progress`) and writes the
run's files. Engines:

- ``--engine graph`` (default): the five nodes (case_player, sensor, fcw, driver_model,
  evaluator) composed in this process under one executor on a fresh context
  (:mod:`fcw_ros.engines.graph`); every case through the whole grid, waiting until every
  expected outcome has arrived (or nothing has come for ``--stall-timeout`` seconds);
- ``--engine core``: the same grid straight on the core, through the evaluation of
  ``python -m fcw_ros.core`` (:func:`fcw_ros.engines.core.evaluate_into`);
- ``--engine dask [--scheduler ADDRESS]``: the core's evaluation in chunks on a Dask
  cluster (:mod:`fcw_ros.engines.dask`; a LocalCluster without an address).

Both write, under ``--out``:

- ``outcomes.csv`` and ``summary.csv`` (SPEC.md section 8), rows in case order then grid
  order; the engines give byte-identical files; ``road_users.csv`` (each case's
  road-user type) when a case is not a cyclist (:mod:`fcw_ros.core.road_users`);
- ``run.json``: data source, grid, counts, versions, timings; ``errors.txt`` (one line
  per rejected case) and ``table1.txt`` (the Table-1-like summary, also printed);
- with the graph, the MCAP bag of every /fcw topic (``bag/``, rosbag2 layout);
- when the cases hold near misses (``kind: conflict``): ``conflicts.csv`` and
  ``nuisance.csv``, their warnings and the nuisance-warning rate per FOV and trigger,
  computed on the core whatever the engine (:mod:`fcw_ros.core.conflict`); conflicts never
  enter the engine, ``outcomes.csv`` or ``summary.csv``.

``UNKNOWN`` cases are classified from their trajectories first (as ``python -m
fcw_ros.core`` does; ``--no-classify`` keeps them). Bad cases are skipped and reported
(case id and field). SIGINT (or SIGTERM) stops the
run cleanly: the bag is finalised and the CSVs hold every finished case; ``--resume``
then completes the rest without recomputing finished cases (an ``outcomes.csv`` of another
grid is refused, as by ``python -m fcw_ros.core --resume``); with nothing left to run it
writes the tables again and starts no engine (no new ``bag_N``). The output directory is
checked before anything is loaded. Exit status (:mod:`fcw_ros.process.exits`): 0 when every
expected outcome is there, 1 when some are missing, 2 on bad arguments, input or an output
that cannot be written (a full disk: the rows written are kept, ``--resume`` continues),
3 on an internal error, 130 when interrupted.

Hook points for more options: :func:`add_study_arguments` (model options, shared with
``python -m fcw_ros.core``, :mod:`fcw_ros.app.options`), :func:`add_output_arguments`
(options of what is written and reported); :func:`main` is the thin wrapper around
:func:`run` (parse, prepare, execute).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
import os
from pathlib import Path
import shlex
import sys
import time
from typing import Any

from fcw_ros.app.core_cli import add_classify_arguments
from fcw_ros.app.layout import next_bag
from fcw_ros.app.loading import classify_unknown, DataSet, drop_duplicates, load_data
from fcw_ros.app.options import add_study_arguments, apply_models, model_notes, models_from_args
from fcw_ros.app.params_file import grid_from_params
from fcw_ros.app.progress import Progress
from fcw_ros.app.run import RunOutputs, RunResult, RunSettings
from fcw_ros.core.case import Case
from fcw_ros.core.conflict import NUISANCE_FILE
from fcw_ros.core.errors import FcwError, FormatError, OutputError, ParameterError
from fcw_ros.core.outputs import check_output_dir
from fcw_ros.core.params import ParamGrid
from fcw_ros.core.uncertainty import add_ci_arguments, benefit_from_args, BenefitOptions
from fcw_ros.engines import Engine, ENGINES
from fcw_ros.engines.dask import MAX_CHUNK_CASES, MIN_CHUNK_CASES
from fcw_ros.engines.graph import check_params_file
from fcw_ros.engines.graph_workers import MIN_SHARD_CASES
from fcw_ros.io.read import add_reader_arguments, reader_options
from fcw_ros.io.results import FORMATS
from fcw_ros.process.exits import (
    add_cli_arguments,
    EXIT_ERROR,
    EXIT_INCOMPLETE,
    EXIT_INTERRUPTED,
    EXIT_OK,
    run_main,
)
from fcw_ros.process.signals import StopFlag

__all__ = ['EXIT_INTERRUPTED', 'EXIT_MISSING', 'EXIT_OK', 'EXIT_USAGE',
           'add_output_arguments', 'build_parser', 'execute', 'main', 'make_engine',
           'parse_args', 'prepare', 'run']

# the exit statuses of every executable (fcw_ros.process.exits), by the names used here
EXIT_MISSING, EXIT_USAGE = EXIT_INCOMPLETE, EXIT_ERROR
#: Accepted --stall-timeout (s): more than a day without any outcome is no run (assumed).
STALL_TIMEOUT_RANGE_S = (0.0, 86400.0)


def add_output_arguments(parser: argparse.ArgumentParser) -> None:
    """What is written and reported (``--format``, ``--report``, ``--record-scenes``)."""
    parser.add_argument('--format', choices=FORMATS, default='csv',
                        help='outcome records as outcomes.csv (default; runs that fit in '
                             'memory) or as the Parquet dataset outcomes.parquet/ (large '
                             'runs: written in row groups, bounded memory)')
    parser.add_argument('--report', action='store_true',
                        help='write the report (figures, report.md, report.html) into DIR')
    parser.add_argument('--record-scenes', type=int, default=0, metavar='N',
                        help='write a viewer bag (DIR/scenes) of the first N cases at the '
                             'best combination')


def build_parser() -> argparse.ArgumentParser:
    """The arguments of ``sweep``."""
    parser = argparse.ArgumentParser(
        prog='sweep', description='Replay every case with a forward collision warning over a '
        'parameter grid (FOV x trigger TTC x reaction time), through the ROS 2 node graph '
        'or straight on the core, and write outcomes.csv, summary.csv, run.json and an MCAP '
        'bag.')
    data = parser.add_mutually_exclusive_group()
    data.add_argument('--cases', metavar='FILE',
                      help='cases: any case source, told by its content (fcw-case/1 JSON '
                           'Lines, case store, CSV or PCM tables, bags, OpenSCENARIO, '
                           'CommonRoad; docs/import.md)')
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
    add_reader_arguments(parser)
    add_study_arguments(parser)
    add_ci_arguments(parser)
    parser.add_argument('--engine', choices=ENGINES, default='graph',
                        help='the ROS 2 node graph (default), the core library only, or the '
                             'core on a Dask cluster')
    parser.add_argument('--resume', action='store_true',
                        help='keep the finished cases of DIR/outcomes.csv, run the rest')
    parser.add_argument('--workers', type=int, default=None, metavar='N',
                        help='processes for --engine core (default: 1); LocalCluster workers '
                             'for --engine dask (default: one per core); graph engine: '
                             'processes each running the five nodes over a share of the '
                             'cases (default: one per core, at most one per '
                             f'{MIN_SHARD_CASES} cases; 1: the five nodes in this process)')
    parser.add_argument('--scheduler', metavar='ADDRESS',
                        help='dask engine: address of a running Dask scheduler (e.g. '
                             'tcp://10.0.0.5:8786); default: a LocalCluster on this machine')
    parser.add_argument('--chunk-cases', type=int, default=None, metavar='N',
                        help='dask engine: cases per task (default: about 8 tasks per '
                             f'worker, {MIN_CHUNK_CASES}-{MAX_CHUNK_CASES} cases each)')
    add_output_arguments(parser)
    parser.add_argument('--no-bag', action='store_true',
                        help='graph engine: do not record the MCAP bag')
    parser.add_argument('--max-in-flight', type=int, default=64, metavar='N',
                        help='graph engine: cases in each graph at once (default: %(default)s)')
    parser.add_argument('--stall-timeout', type=float, default=60.0, metavar='S',
                        help='graph engine: give up when no outcome comes for S seconds, '
                             f'> {STALL_TIMEOUT_RANGE_S[0]:g} and <= '
                             f'{STALL_TIMEOUT_RANGE_S[1]:g} (default: %(default)s)')
    parser.add_argument('--executor', choices=('events', 'single'), default='events',
                        help='graph engine: rclpy executor (default: %(default)s)')
    parser.add_argument('--external', metavar='STAGE[,STAGE]', default='',
                        help='stream engine: do not start our node for these stages (sensor, '
                             'fcw, driver_model, evaluator); wait for whatever node answers on '
                             'their topics (docs/stream.md)')
    parser.add_argument('--realtime', type=float, default=None, metavar='FACTOR',
                        help='stream engine: publish the steps on a wall-clock timer at '
                             'FACTOR x real time without waiting for the answers (the '
                             'outcomes may then depend on the machine load)')
    parser.add_argument('--step-timeout', type=float, default=10.0, metavar='S',
                        help='stream engine: wall time a step waits for every stage before '
                             'the case counts as stalled (default: %(default)s)')
    parser.add_argument('--match-timeout', type=float, default=30.0, metavar='S',
                        help='stream engine: wall time to wait for the stages to match the '
                             'stream topics before the first step (default: %(default)s)')
    parser.add_argument('--transport', choices=('auto', 'direct', 'dds'), default='auto',
                        help='stream engine: in-process delivery (direct), DDS, or direct '
                             'unless a stage is external or --realtime (default: %(default)s)')
    add_classify_arguments(parser)
    parser.add_argument('--quiet', action='store_true', help='no progress bar, no table')
    return add_cli_arguments(parser, incomplete='some expected outcome is missing (the graph '
                             'stalled: nothing came for --stall-timeout seconds)')


def parse_args(argv: Sequence[str] | None) -> argparse.Namespace:
    """Parsed and checked arguments (argparse exits with status 2 on a bad one)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.workers is not None and args.workers < 1:
        parser.error('--workers must be >= 1')
    if args.chunk_cases is not None and args.chunk_cases < 1:
        parser.error('--chunk-cases must be >= 1')
    if args.scheduler and args.engine != 'dask':
        parser.error('--scheduler needs --engine dask')
    if args.engine != 'stream' and (args.external or args.realtime is not None):
        parser.error('--external and --realtime need --engine stream')
    if args.realtime is not None and not 0.0 < args.realtime <= 1e6:
        parser.error(f'--realtime must be > 0 and <= 1e6, got {args.realtime:g}')
    if not 0.0 < args.step_timeout <= 86400.0:
        parser.error(f'--step-timeout must be > 0 and <= 86400 s, got {args.step_timeout:g}')
    if not 0.0 < args.match_timeout <= 86400.0:
        parser.error(f'--match-timeout must be > 0 and <= 86400 s, got {args.match_timeout:g}')
    if args.external:
        from fcw_ros.nodes.stream.loop import check_external  # noqa: PLC0415

        try:
            args.external = ','.join(check_external(args.external))
        except ParameterError as exc:
            parser.error(str(exc))
    if args.max_in_flight < 0:
        parser.error('--max-in-flight must be >= 0')
    low, high = STALL_TIMEOUT_RANGE_S
    if not low < args.stall_timeout <= high:   # (NaN too)
        parser.error(f'--stall-timeout must be > {low:g} and <= {high:g} s, got '
                     f'{args.stall_timeout:g}')
    if args.record_scenes < 0:
        parser.error('--record-scenes must be >= 0')
    try:   # a bad model key or value stops the run before anything is loaded
        models_from_args(args)
    except (ParameterError, FormatError) as exc:
        parser.error(str(exc))
    try:
        args.benefit = benefit_from_args(args)
    except (ValueError, FcwError) as exc:
        parser.error(str(exc))
    return args


def main(argv: Sequence[str] | None = None) -> int:
    """Run a sweep; see ``sweep --help`` (exit statuses: :mod:`fcw_ros.process.exits`)."""
    return run_main('sweep', run, argv)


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
    if args.params_file:   # the node sections too, whichever engine runs (one table each)
        check_params_file(args.params_file)
    data = load_data(args.cases, args.bag, **reader_options(args))
    drop_duplicates(data)
    if classify_unknown(data, traffic=args.traffic, enabled=not args.no_classify):
        say(f'classified {data.classified} UNKNOWN case(s) from their trajectories '
            f'({args.traffic}-hand traffic)')
    return data, grid, {'load_s': time.perf_counter() - t0}


def run(argv: Sequence[str] | None) -> int:
    """Parse, prepare, execute: the whole command (what :func:`main` wraps)."""
    args = parse_args(argv)
    check_output_dir(args.out)   # before any work: one line naming the directory
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    try:
        data, grid, timings = prepare(args)
    except FcwError as exc:
        print(f'sweep: error: {exc}', file=sys.stderr)
        return EXIT_USAGE
    return execute(args, data, grid, timings=timings, argv=argv)


def make_engine(args: argparse.Namespace, data: DataSet, out_dir: Path) -> Engine:
    """The engine ``--engine`` names, with its options from ``args``."""
    if args.engine == 'core':
        from fcw_ros.engines.core import CoreEngine  # noqa: PLC0415

        return CoreEngine(workers=args.workers or 1)
    if args.engine == 'dask':
        from fcw_ros.engines.dask import DaskEngine  # noqa: PLC0415

        return DaskEngine(scheduler=args.scheduler, workers=args.workers,
                          chunk_cases=args.chunk_cases)
    if args.engine == 'stream':
        from fcw_ros.engines.stream import StreamEngine  # noqa: PLC0415
        from fcw_ros.nodes.stream.loop import check_external  # noqa: PLC0415

        return StreamEngine(external=check_external(args.external), realtime=args.realtime,
                            step_timeout_s=args.step_timeout,
                            match_timeout_s=args.match_timeout, transport=args.transport,
                            bag_path='' if args.no_bag else str(next_bag(out_dir, args.resume)))
    from fcw_ros.engines.graph import GraphEngine  # noqa: PLC0415

    bag = '' if args.no_bag else str(next_bag(out_dir, args.resume))
    return GraphEngine(source=data.source, bag_path=bag, params_file=args.params_file,
                       max_in_flight=args.max_in_flight, stall_timeout_s=args.stall_timeout,
                       executor=args.executor, workers=args.workers)


def execute(args: argparse.Namespace, data: DataSet, grid: ParamGrid, *,
            timings: dict[str, float] | None = None,
            argv: Sequence[str] | None = None) -> int:
    """Everything a sweep does after loading: the run pipeline (:mod:`fcw_ros.app.run`)
    with the engine of ``--engine``, then the report and scene options.

    :param args: from :func:`parse_args`
    :param data: from :func:`prepare` (not changed)
    :param grid: from :func:`prepare`
    :param timings: timings so far, recorded in ``run.json``
    :param argv: the command line, recorded in ``run.json`` (default ``sys.argv[1:]``)
    :returns: the exit status
    """
    say = _say(args)
    grid_or_code = _checked(args, data, grid)
    if isinstance(grid_or_code, int):
        return grid_or_code
    grid = grid_or_code
    outputs = RunOutputs(data, grid, RunSettings(
        Path(args.out), args.engine, args.format, args.resume,
        getattr(args, 'benefit', None) or BenefitOptions(),
        shlex.join(['sweep', *(sys.argv[1:] if argv is None else argv)]),
        timings=dict(timings or {}), stream=_stream_options(args)))
    outputs.start()
    if data.conflicts:
        say(f'{len(data.conflicts)} conflict(s) (near misses) run for their warnings: '
            f'nuisance-warning rates in {outputs.out_dir / NUISANCE_FILE}')
        if not data.cases:
            return EXIT_OK
    try:   # the core command's resume: complete cases of this grid; another grid is refused
        todo = outputs.resume()
    except FcwError as exc:
        print(f'sweep: error: cannot resume: {exc}', file=sys.stderr)
        return EXIT_USAGE
    if args.resume:
        say(f'resume: {outputs.n_resumed} finished case(s) kept, {len(todo)} to run')
    progress = Progress(len(todo), enabled=not args.quiet)
    stop = StopFlag()
    try:
        run = outputs.run(lambda: make_engine(args, data, outputs.out_dir),
                          progress=progress, stop=stop.is_set)
    except OutputError as exc:
        print(f'\nsweep: error: {exc} (rerun with --resume once it can be written)',
              file=sys.stderr)
        return EXIT_USAGE
    except FcwError as exc:
        print(f'\nsweep: error: {exc}', file=sys.stderr)
        return EXIT_USAGE
    finally:
        stop.restore()
    progress.finish(len(run.engine.finished_ids))
    for note in run.engine.notes:   # also in errors.txt
        print(f'sweep: warning: {note}', file=sys.stderr)
    code = _outcome(args, data, grid, run)
    if code == EXIT_OK and args.report:
        code = max(code, _report(outputs.out_dir, data.source))
    if code == EXIT_OK and args.record_scenes:
        code = max(code, _scenes(outputs.out_dir, data.cases[:args.record_scenes], grid,
                                 run.rows))
    return code


def _stream_options(args: argparse.Namespace) -> dict[str, Any]:
    """The stream engine's options as run.json records them (empty for other engines)."""
    if args.engine != 'stream':
        return {}
    return {'external': args.external.split(',') if args.external else [],
            'realtime': args.realtime, 'step_timeout_s': args.step_timeout,
            'outcomes_may_depend_on_load': args.realtime is not None}


def _checked(args: argparse.Namespace, data: DataSet, grid: ParamGrid) -> ParamGrid | int:
    """Say what loading found; the grid with the model options, or the exit status."""
    say = _say(args)
    if data.note:
        say(f'note: {data.note}')
    for error in data.errors:
        print(f'sweep: skipped bad case: {error}', file=sys.stderr)
    for warning in data.warnings:
        print(f'sweep: {warning}', file=sys.stderr)
    if not data.cases and not data.conflicts:
        print('sweep: error: no valid case to run', file=sys.stderr)
        return EXIT_USAGE
    try:
        grid = apply_models(grid, models_from_args(args))
    except (ParameterError, FormatError) as exc:
        print(f'sweep: error: {exc}', file=sys.stderr)
        return EXIT_USAGE
    for note in model_notes(args, grid):
        say(note)
    return grid


def _outcome(args: argparse.Namespace, data: DataSet, grid: ParamGrid, run: RunResult) -> int:
    """Print the table and what is missing; the exit status of a finished run."""
    expected = len(data.cases)
    for case_id, reason in run.invalid.items():
        print(f'sweep: invalid case {case_id}: {reason}', file=sys.stderr)
    if not args.quiet and run.rows:
        print(f'\n{data.source}: {expected} cases x {len(grid)} combinations '
              f'({args.engine}, {run.engine.seconds:.2f} s)\n')
        print(run.table)
    if run.interrupted:
        print(f'sweep: interrupted; {len(run.finished)}/{expected} cases finished, written to '
              f'{args.out} (rerun with --resume to complete)', file=sys.stderr)
        return EXIT_INTERRUPTED
    if run.missing:
        stalled = run.stalled_cases
        if stalled:
            print(f'sweep: error: {len(stalled)} case(s) stalled, written with '
                  f'{run.engine.stalled_rows} row(s) not_evaluated (reason stalled; in no '
                  'rate; --resume runs them again): ' + ', '.join(stalled[:10])
                  + (' ...' if len(stalled) > 10 else ''), file=sys.stderr)
        missing = [case_id for case_id in run.missing if case_id not in set(stalled)]
        if missing:
            print(f'sweep: error: {len(missing)} case(s) without outcomes'
                  + (' (stalled)' if run.stalled else '') + ': '
                  + ', '.join(missing[:10]) + (' ...' if len(missing) > 10 else ''),
                  file=sys.stderr)
        return EXIT_MISSING
    return EXIT_OK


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
