# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The command line of the core: ``python -m fcw_ros.core --cases FILE --out DIR``.

Runs every case of an ``fcw-case/1`` file over a parameter grid (the paper's by default)
and writes into ``DIR``:

- ``outcomes.csv`` and ``summary.csv`` (SPEC.md section 8);
- ``errors.txt``: one line per rejected case (file:line, case id, field, reason), empty
  when every case was good;
- ``table1.txt``: the Table-1-like text table, also printed on stdout;
- ``run.json``: what was run (data source label, whether synthetic, case file, number of
  cases, grid, versions, time, command), read by the report.

Exit status: 0 on success (also when bad cases were skipped, unless ``--strict``), 1 when
the case file cannot be read or holds no valid case (or, with ``--strict``, any bad case),
2 for invalid parameters (argparse style), 130 when interrupted (the rows written so far
stay in ``outcomes.csv``; ``--resume`` continues from them).

:func:`run_core` is the same run as a function. Its parts are shared with the ``sweep``
executable, so that ``sweep --engine core`` and this command evaluate, write, resume and
report rejected cases through one code path: :func:`evaluate_into` (the chunked evaluation,
each chunk appended to ``outcomes.csv`` and flushed as it finishes), :func:`resume_records`
(the complete cases of an interrupted run) and :func:`write_errors` (``errors.txt``).
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from datetime import datetime, UTC
import functools
import json
import os
from pathlib import Path
import platform
import shlex
import sys
from typing import Any, TextIO

import numpy
import shapely

import fcw_ros
from fcw_ros.core.case import Case, G
from fcw_ros.core.errors import FcwError, FormatError, ParameterError
from fcw_ros.core.evaluate import OutcomeRecord, run_sweep, tuned_gc
from fcw_ros.core.params import PAPER_GRID, ParamGrid
from fcw_ros.core.results import (
    completed_case_ids,
    format_table1,
    OutcomeWriter,
    read_outcomes_csv,
    summarize,
    SummaryRow,
    write_outcomes_csv,
    write_summary_csv,
)
from fcw_ros.io.cases import error_record, load_cases, LoadResult

__all__ = ['Classifier', 'RunResult', 'apply_classifier', 'build_parser', 'evaluate_into',
           'grid_from_args', 'main', 'resume_records', 'run_core', 'run_info', 'write_errors']

Classifier = Callable[[Case], str]
"""Maps a case to a scenario label (CN, CF, L, TL, TR, OTHER); used for UNKNOWN cases."""

OUTCOMES_FILE = 'outcomes.csv'
SUMMARY_FILE = 'summary.csv'
ERRORS_FILE = 'errors.txt'
TABLE_FILE = 'table1.txt'
RUN_FILE = 'run.json'
CHUNK_CASES = 256
_MAX_ERRORS_SHOWN = 20


@dataclass
class RunResult:
    """What :func:`run_core` did.

    :param n_cases: valid cases in the file
    :param errors: rejected lines of the case file
    :param records: every outcome record (resumed ones first), case then grid order
    :param summary: the summary rows written to summary.csv
    :param n_resumed: cases taken over from an earlier outcomes.csv (``resume=True``)
    """

    n_cases: int = 0
    errors: list[FcwError] = field(default_factory=list)
    records: list[OutcomeRecord] = field(default_factory=list)
    summary: list[SummaryRow] = field(default_factory=list)
    n_resumed: int = 0


def apply_classifier(cases: Sequence[Case], classify: Classifier | None) -> list[Case]:
    """Give every ``UNKNOWN`` case the label ``classify`` returns; other cases are kept.

    With ``classify=None`` UNKNOWN cases keep their label and are summarised as their
    own group.

    :param cases: validated cases
    :param classify: case -> scenario label, or None
    """
    if classify is None:
        return list(cases)
    return [case.with_scenario(classify(case)) if case.scenario == 'UNKNOWN' else case
            for case in cases]


def resume_records(path: str | os.PathLike[str], cases: Sequence[Case],
                   grid: ParamGrid) -> list[OutcomeRecord]:
    """Rows of an interrupted run that can be kept: complete cases of these cases and grid.

    :param path: the earlier ``outcomes.csv`` (a missing file keeps nothing)
    :param cases: the cases of this run
    :param grid: the grid of this run
    :returns: the rows of every case that has all combinations of ``grid``, in file order
    :raises FormatError: when the file holds a combination that is not in ``grid``
    """
    path = Path(path)
    if not path.exists():
        return []
    old = read_outcomes_csv(path, allow_truncated=True)
    combos = grid.combinations()
    wanted = set(combos)
    foreign = [r for r in old if (r.fov_deg, r.trigger_ttc_s, r.reaction_s) not in wanted]
    if foreign:
        r = foreign[0]
        raise FormatError(str(path), f'cannot resume: combination FOV {r.fov_deg:g} / '
                          f'trigger {r.trigger_ttc_s:g} / DR {r.reaction_s:g} is not in the '
                          'grid of this run (remove the file or run without --resume)')
    ids = {case.case_id for case in cases}
    complete = completed_case_ids(old, combos) & ids
    return [r for r in old if r.case_id in complete]


_resume_records = resume_records


def write_errors(path: str | os.PathLike[str], errors: Sequence[FcwError]) -> None:
    """``errors.txt``: one line per rejected case (file:line, case id, field, reason).

    :param path: the file (replaced; empty when there is no error)
    :param errors: the rejected cases
    """
    with open(path, 'w', encoding='utf-8') as handle:
        for error in errors:
            handle.write(f'{error_record(error)}\n')


def evaluate_into(writer: OutcomeWriter | None, cases: Sequence[Case], grid: ParamGrid, *,
                  workers: int = 1, progress: Callable[[int], None] | None = None,
                  stop: Callable[[], bool] | None = None) -> tuple[list[OutcomeRecord], bool]:
    """Evaluate the cases chunk by chunk; each chunk's rows go to ``writer`` (flushed).

    Chunks of :data:`CHUNK_CASES` cases per worker, in case order, under
    :func:`~fcw_ros.core.evaluate.tuned_gc`; an interrupted run keeps every finished chunk.

    :param writer: where the rows of each chunk are written (None writes nothing)
    :param cases: the cases
    :param grid: the grid
    :param workers: processes of :func:`~fcw_ros.core.evaluate.run_sweep`
    :param progress: called with the number of cases done so far (in this call)
    :param stop: polled before each chunk; True ends the run early
    :returns: the records (case then grid order) and whether ``stop`` ended the run
    """
    size = max(1, CHUNK_CASES * max(1, workers))
    records: list[OutcomeRecord] = []
    with tuned_gc():
        for start in range(0, len(cases), size):
            if stop is not None and stop():
                return records, True
            chunk = run_sweep(cases[start:start + size], grid, workers=workers)
            if writer is not None:
                writer.write(chunk)
            records.extend(chunk)
            if progress is not None:
                progress(min(start + size, len(cases)))
    return records, False


def run_info(loaded: LoadResult, cases: Sequence[Case], grid: ParamGrid, *,
             source_label: str | None = None, command: str | None = None) -> dict[str, Any]:
    """The ``run.json`` object of a run (keys as the report reads them).

    The cases count as synthetic when every one has ``meta.synthetic`` true; the label
    is then 'synthetic cases' (with the population named in ``meta.population``, if
    any), else 'case file NAME'.

    :param loaded: the loaded case file
    :param cases: the cases evaluated
    :param grid: the grid
    :param source_label: overrides the data source label
    :param command: the command line, if any
    """
    synthetic = bool(cases) and all(case.meta.get('synthetic') is True for case in cases)
    if source_label is None:
        if synthetic:
            populations = sorted({str(case.meta['population']) for case in cases
                                  if 'population' in case.meta})
            source_label = 'synthetic cases' + (f' ({", ".join(populations)})'
                                                if populations else '')
        else:
            source_label = f'case file {Path(loaded.source).name}' if loaded.source else \
                'cases given in memory'
    versions = {'fcw_ros': fcw_ros.__version__, 'python': platform.python_version(),
                'numpy': numpy.__version__, 'shapely': shapely.__version__}
    return {
        'source': source_label,
        'synthetic': synthetic,
        'cases_file': loaded.source or None,
        'n_cases': len(cases),
        'n_rejected': len(loaded.errors),
        'grid': {'fovs_deg': list(grid.fovs_deg), 'triggers_s': list(grid.triggers_s),
                 'reactions_s': list(grid.reactions_s), 'range_m': grid.range_m,
                 'decel_mps2': grid.decel_mps2, 'visibility': grid.visibility,
                 'mount_x': grid.mount_x, 'mount_y': grid.mount_y},
        'versions': {k: v for k, v in versions.items() if v is not None},
        'created': datetime.now(UTC).isoformat(timespec='seconds'),
        'command': command,
        'engine': 'core',
    }


def run_core(cases: str | os.PathLike[str] | LoadResult, out_dir: str | os.PathLike[str],
             grid: ParamGrid = PAPER_GRID, *, workers: int = 1,
             classify: Classifier | None = None, resume: bool = False,
             progress: Callable[[int, int], None] | None = None,
             source_label: str | None = None, command: str | None = None) -> RunResult:
    """Evaluate a case file over ``grid`` and write the result files into ``out_dir``.

    Outcomes are written chunk by chunk as they are computed (and flushed), so an
    interrupted run keeps what it finished; with ``resume`` the complete cases of an
    existing ``outcomes.csv`` are kept and only the others are evaluated.

    :param cases: ``fcw-case/1`` file (``.jsonl`` or ``.jsonl.gz``), or cases already
        loaded (a :class:`~fcw_ros.io.cases.LoadResult`, e.g. from an importer)
    :param out_dir: output directory (created)
    :param grid: parameter grid
    :param workers: processes for the evaluation
    :param classify: labels UNKNOWN cases (see :func:`apply_classifier`)
    :param resume: continue an interrupted run in ``out_dir``
    :param progress: called as ``progress(cases_done, cases_total)``
    :param source_label: data source label for ``run.json`` (see :func:`run_info`)
    :param command: command line recorded in ``run.json``
    :raises FormatError: the case file cannot be read, or ``resume`` finds a foreign file
    :raises ParameterError: the grid is invalid
    """
    grid.validate()
    out = Path(out_dir)
    loaded = cases if isinstance(cases, LoadResult) else load_cases(cases, workers=workers)
    out.mkdir(parents=True, exist_ok=True)
    result = RunResult(n_cases=len(loaded.cases), errors=list(loaded.errors))
    write_errors(out / ERRORS_FILE, loaded.errors)
    case_list = apply_classifier(loaded.cases, classify)
    info = run_info(loaded, case_list, grid, source_label=source_label, command=command)
    (out / RUN_FILE).write_text(json.dumps(info, indent=2) + '\n', encoding='utf-8')
    outcomes_path = out / OUTCOMES_FILE
    kept = resume_records(outcomes_path, case_list, grid) if resume else []
    if resume:
        # Rewrite the file with the complete cases only: no half case, no cut line.
        write_outcomes_csv(outcomes_path, kept)
    done_ids = {r.case_id for r in kept}
    todo = [case for case in case_list if case.case_id not in done_ids]
    result.n_resumed = len(case_list) - len(todo)
    total = len(case_list)

    def report(done: int) -> None:
        if progress is not None:
            progress(result.n_resumed + done, total)

    with OutcomeWriter(outcomes_path, append=resume) as writer:
        new, _ = evaluate_into(writer, todo, grid, workers=workers, progress=report)
    result.records = [*kept, *new]
    result.summary = summarize(result.records)
    write_summary_csv(out / SUMMARY_FILE, result.summary)
    (out / TABLE_FILE).write_text(format_table1(result.summary) if result.summary else '',
                                  encoding='utf-8')
    return result


# --------------------------------------------------------------------------- argparse

def _float(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'not a number: {text!r}') from None


def _workers(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'not an integer: {text!r}') from None
    if value < 1:
        raise argparse.ArgumentTypeError(f'must be >= 1, got {value}')
    return value


def build_parser(prog: str = 'python -m fcw_ros.core') -> argparse.ArgumentParser:
    """The argument parser (defaults: the paper's grid, SPEC.md section 7)."""
    parser = argparse.ArgumentParser(
        prog=prog,
        description='Replay car-to-cyclist cases with a forward collision warning over a '
                    'parameter grid and write outcomes.csv and summary.csv.')
    parser.add_argument('--cases', required=True, metavar='FILE',
                        help='fcw-case/1 file (.jsonl or .jsonl.gz)')
    parser.add_argument('--out', required=True, metavar='DIR', help='output directory')
    parser.add_argument('--fov', nargs='+', type=_float, default=list(PAPER_GRID.fovs_deg),
                        metavar='DEG', help='sensor half-angles in degrees '
                        '(default: %(default)s)')
    parser.add_argument('--trigger', nargs='+', type=_float,
                        default=list(PAPER_GRID.triggers_s), metavar='S',
                        help='FCW trigger TTCs in s (default: %(default)s)')
    parser.add_argument('--reaction', nargs='+', type=_float,
                        default=list(PAPER_GRID.reactions_s), metavar='S',
                        help='driver reaction times in s (default: %(default)s)')
    parser.add_argument('--range', type=_float, default=PAPER_GRID.range_m, metavar='M',
                        dest='range_m', help='sensor range in m (default: %(default)s)')
    parser.add_argument('--decel-g', type=_float, default=PAPER_GRID.decel_mps2 / G,
                        metavar='G', help='braking deceleration in g (default: 0.8)')
    parser.add_argument('--visibility', choices=('centre', 'any_point'), default='centre',
                        help='cyclist centre only, or centre and box corners '
                        '(default: %(default)s)')
    parser.add_argument('--mount-x', type=_float, default=0.0, metavar='M',
                        help='sensor offset forward of the car centre in m (default: 0)')
    parser.add_argument('--mount-y', type=_float, default=0.0, metavar='M',
                        help='sensor offset left of the car centre in m (default: 0)')
    parser.add_argument('--workers', type=_workers, default=1, metavar='N',
                        help='processes (default: 1)')
    parser.add_argument('--resume', action='store_true',
                        help='keep the complete cases of an existing DIR/outcomes.csv and '
                        'evaluate only the others')
    parser.add_argument('--strict', action='store_true',
                        help='exit with status 1 if any case was rejected')
    parser.add_argument('--source', metavar='LABEL', dest='source_label',
                        help='data source label written to DIR/run.json (default: from the '
                        'case file name, or "synthetic cases" when every case says so)')
    add_classify_arguments(parser)
    parser.add_argument('--quiet', action='store_true', help='no progress on stderr')
    return parser


def add_classify_arguments(parser: argparse.ArgumentParser) -> None:
    """``--traffic`` and ``--no-classify``, shared by this CLI and ``sweep``."""
    parser.add_argument('--traffic', choices=('right', 'left'), default='right',
                        help='driving side used to classify UNKNOWN cases into nearside and '
                        'farside, turning left and right (default: %(default)s)')
    parser.add_argument('--no-classify', action='store_true',
                        help='keep UNKNOWN cases UNKNOWN instead of classifying them from '
                        'their trajectories')


def default_classifier(traffic: str = 'right') -> Classifier:
    """The trajectory classifier of fcw_ros.data for UNKNOWN cases.

    Imported here, at the command-line layer, so that the simulation modules of the core
    do not depend on the data package.
    """
    from fcw_ros.data.classify import classify_case  # noqa: PLC0415 (see above)

    return functools.partial(classify_case, traffic=traffic)


def grid_from_args(args: argparse.Namespace) -> ParamGrid:
    """The validated grid of parsed arguments.

    :raises ParameterError: naming the bad parameter
    """
    return ParamGrid(fovs_deg=tuple(args.fov), triggers_s=tuple(args.trigger),
                     reactions_s=tuple(args.reaction), range_m=args.range_m,
                     mount_x=args.mount_x, mount_y=args.mount_y, visibility=args.visibility,
                     decel_mps2=args.decel_g * G).validate()


_OPTION_OF = {'fovs_deg': '--fov', 'triggers_s': '--trigger', 'reactions_s': '--reaction',
              'range_m': '--range', 'decel_mps2': '--decel-g', 'mount_x': '--mount-x',
              'mount_y': '--mount-y', 'visibility': '--visibility'}


def _option_message(error: ParameterError) -> str:
    base = error.name.split('[')[0]
    option = _OPTION_OF.get(base)
    prefix = f'argument {option}: ' if option else ''
    return f'{prefix}{error}'


def _report_errors(errors: Sequence[FcwError], out: Path, stream: TextIO) -> None:
    for error in errors[:_MAX_ERRORS_SHOWN]:
        stream.write(f'skipped: {error_record(error)}\n')
    if len(errors) > _MAX_ERRORS_SHOWN:
        stream.write(f'... and {len(errors) - _MAX_ERRORS_SHOWN} more\n')
    if errors:
        stream.write(f'{len(errors)} case line(s) rejected; listed in {out / ERRORS_FILE}\n')


def main(argv: Sequence[str] | None = None, *, classify: Classifier | None = None,
         stdout: TextIO | None = None, stderr: TextIO | None = None) -> int:
    """Entry point of ``python -m fcw_ros.core``.

    :param argv: arguments (default: ``sys.argv[1:]``)
    :param classify: labels UNKNOWN cases; None means the trajectory classifier of
        :mod:`fcw_ros.data.classify` (``--traffic``), or none with ``--no-classify``
    :param stdout: stream for the table (default: ``sys.stdout``)
    :param stderr: stream for progress and errors (default: ``sys.stderr``)
    :returns: exit status
    """
    out_stream = stdout or sys.stdout
    err_stream = stderr or sys.stderr
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        grid = grid_from_args(args)
    except ParameterError as exc:
        parser.error(_option_message(exc))  # exits with status 2
    out = Path(args.out)
    if classify is None and not args.no_classify:
        classify = default_classifier(args.traffic)

    def progress(done: int, total: int) -> None:
        if not args.quiet:
            err_stream.write(f'evaluated {done}/{total} cases\n')
            err_stream.flush()

    try:
        result = run_core(args.cases, out, grid, workers=args.workers, classify=classify,
                          resume=args.resume, progress=progress,
                          source_label=args.source_label,
                          command=shlex.join(['python', '-m', 'fcw_ros.core',
                                              *(sys.argv[1:] if argv is None else argv)]))
    except KeyboardInterrupt:
        err_stream.write(f'interrupted: the rows written so far are in {out / OUTCOMES_FILE}; '
                         'run again with --resume to continue\n')
        return 130
    except FormatError as exc:
        err_stream.write(f'{parser.prog}: error: {exc}\n')
        return 1
    _report_errors(result.errors, out, err_stream)
    if result.n_cases == 0:
        err_stream.write(f'{parser.prog}: error: no valid case in {args.cases}\n')
        return 1
    if result.n_resumed and not args.quiet:
        err_stream.write(f'resumed: {result.n_resumed} case(s) kept from the earlier run\n')
    out_stream.write(format_table1(result.summary))
    out_stream.write(f'\n{result.n_cases} case(s) x {len(grid)} combination(s) = '
                     f'{len(result.records)} simulations; results in {out}\n')
    if args.strict and result.errors:
        return 1
    return 0
