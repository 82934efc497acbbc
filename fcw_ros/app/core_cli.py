# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The arguments, resume and labelling that ``python -m fcw_ros.core``
(:mod:`fcw_ros.app.core_command`) shares with ``sweep``, so that both resume and label
cases through one code path (the run itself: :mod:`fcw_ros.app.run`; the chunked
evaluation: :mod:`fcw_ros.engines.core`):

- :func:`build_parser`, :func:`add_classify_arguments`, :func:`grid_from_args`: the
  arguments and the validated grid;
- :func:`resume_records`: the complete cases of an interrupted run;
- :func:`apply_classifier`: a classifier (any ``Case -> label`` function) applied to the
  ``UNKNOWN`` cases.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Sequence
import os
from pathlib import Path

from fcw_ros.core.case import Case
from fcw_ros.core.errors import FormatError, ParameterError
from fcw_ros.core.evaluate import OutcomeRecord
from fcw_ros.core.params import DEFAULT_RANGE_M, PAPER_GRID, ParamGrid
from fcw_ros.core.results import completed_case_ids, not_evaluated_ids, read_outcomes_csv
from fcw_ros.process.arguments import whole_number

__all__ = ['Classifier', 'add_classify_arguments', 'apply_classifier', 'build_parser',
           'grid_from_args', 'option_message', 'resume_records']

Classifier = Callable[[Case], str]
"""Maps a case to a scenario label (CN, CF, L, TL, TR, OTHER); used for UNKNOWN cases."""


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
    :returns: the rows of every case that has all combinations of ``grid`` and no
        ``not_evaluated`` row (a stalled case is run again: its rows are dropped), in file
        order
    :raises FormatError: when the file holds a combination that is not in ``grid``
    """
    path = Path(path)
    if not path.exists():
        return []
    if not grid.paper_method():
        return _resume_models(path, cases, grid)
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


def _resume_models(path: Path, cases: Sequence[Case], grid: ParamGrid) -> list[OutcomeRecord]:
    """resume_records with model keys: a case is complete when each of its combinations
    (FOV, trigger, reaction or distribution, grid values) has rows of total probability 1."""
    base_model = grid.base.reaction_model
    old = read_outcomes_csv(path, allow_truncated=True, reaction_model=base_model)
    wanted: set[tuple[object, ...]] = set()
    for setting in grid.settings():
        model = setting.config.reaction_model
        reactions: Sequence[float | None] = (grid.reactions_s if setting.config.fixed_reaction
                                             else (None,))
        wanted.update((fov, trigger, reaction, setting.values, model) for fov in grid.fovs_deg
                      for trigger in grid.triggers_s for reaction in reactions)
    mass: dict[str, dict[tuple[object, ...], float]] = {}
    unfinished = set(not_evaluated_ids(old))   # a stalled case is run again
    for r in old:
        key = (r.fov_deg, r.trigger_ttc_s, r.reaction_s if r.reaction_model == 'fixed' else None,
               r.grid_values, r.reaction_model)
        if key not in wanted:
            raise FormatError(str(path), f'cannot resume: combination {key} is not in the grid '
                              'of this run (remove the file or run without --resume)')
        per_case = mass.setdefault(r.case_id, {})
        per_case[key] = per_case.get(key, 0.0) + r.probability
    ids = {case.case_id for case in cases}
    complete = {case_id for case_id, per_case in mass.items() if case_id in ids
                and case_id not in unfinished and set(per_case) == wanted
                and all(abs(p - 1.0) <= 1e-9 for p in per_case.values())}
    return [r for r in old if r.case_id in complete]


# --------------------------------------------------------------------------- argparse

def _float(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'not a number: {text!r}') from None


def build_parser(prog: str = 'python -m fcw_ros.core') -> argparse.ArgumentParser:
    """The argument parser (defaults: the paper's grid, SPEC.md section 7)."""
    parser = argparse.ArgumentParser(
        prog=prog,
        description='Replay car-to-cyclist cases with a forward collision warning over a '
                    'parameter grid and write outcomes.csv and summary.csv.')
    parser.add_argument('--cases', required=True, metavar='FILE',
                        help='cases: any case source, told by its content (fcw-case/1 JSON Lines, '
                             'case store, CSV or PCM tables, bags, OpenSCENARIO, CommonRoad; '
                             'docs/import.md)')
    parser.add_argument('--out', required=True, metavar='DIR', help='output directory')
    parser.add_argument('--fov', nargs='+', type=_float, default=list(PAPER_GRID.fovs_deg),
                        metavar='DEG', help='sensor half-angles in degrees '
                        '(default: %(default)s)')
    parser.add_argument('--trigger', nargs='+', type=_float,
                        default=list(PAPER_GRID.triggers_s), metavar='S',
                        help='FCW trigger TTCs in s (default: %(default)s)')
    # None = not given (the paper's value): a model key for the same thing is then allowed
    parser.add_argument('--reaction', nargs='+', type=_float, default=None, metavar='S',
                        help='driver reaction times in s (default: '
                        f'{list(PAPER_GRID.reactions_s)}; ignored where driver.reaction is '
                        'not fixed)')
    # shorthands of --set KEY=VALUE (fcw_ros.app.options.SHORTHANDS)
    parser.add_argument('--range', type=_float, default=None, metavar='M',
                        dest='range_m', help='sensor range in m: --set sensor.range_m=M '
                        f'(default: {DEFAULT_RANGE_M:g})')
    parser.add_argument('--decel-g', type=_float, default=None,
                        metavar='G', help='braking deceleration in g: --set '
                        'brake.decel_mps2=G*9.81 (default: 0.8)')
    parser.add_argument('--visibility', choices=('centre', 'any_point'), default=None,
                        help='cyclist centre only, or centre and box corners: --set '
                        'sensor.visibility=... (default: centre; the key has more values)')
    parser.add_argument('--mount-x', type=_float, default=None, metavar='M',
                        help='sensor offset forward of the car centre in m: --set '
                        'sensor.mount_x=M (default: 0)')
    parser.add_argument('--mount-y', type=_float, default=None, metavar='M',
                        help='sensor offset left of the car centre in m: --set '
                        'sensor.mount_y=M (default: 0)')
    parser.add_argument('--workers', type=whole_number(1), default=1, metavar='N',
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


def grid_from_args(args: argparse.Namespace) -> ParamGrid:
    """The validated lists of the grid of parsed arguments (the keys:
    :func:`fcw_ros.app.options.models_from_args`).

    :raises ParameterError: naming the bad parameter
    """
    reactions = PAPER_GRID.reactions_s if args.reaction is None else tuple(args.reaction)
    return ParamGrid(fovs_deg=tuple(args.fov), triggers_s=tuple(args.trigger),
                     reactions_s=reactions).validate()


_OPTION_OF = {'fovs_deg': '--fov', 'triggers_s': '--trigger', 'reactions_s': '--reaction'}


def option_message(error: ParameterError) -> str:
    """A grid error as argparse reports it: ``argument --fov: ...``."""
    base = error.name.split('[')[0]
    option = _OPTION_OF.get(base)
    prefix = f'argument {option}: ' if option else ''
    return f'{prefix}{error}'
