# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Output paths checked before the work, disk errors caught where the files are written.

The full disk is a 64 KiB tmpfs and the read-only directory a read-only tmpfs (fixtures of
test/conftest.py; root is needed to mount them, the tests are skipped otherwise).
"""

from __future__ import annotations

import dataclasses
import os
from pathlib import Path
import stat

import pytest

from fcw_ros.core.columns import OutcomeColumns
from fcw_ros.core.errors import OutputError
from fcw_ros.core.evaluate import evaluate_case, OutcomeRecord
from fcw_ros.core.outputs import (
    atomic_output,
    atomic_path,
    check_output_dir,
    check_output_file,
)
from fcw_ros.core.params import PAPER_GRID
from fcw_ros.core.results import (
    OutcomeWriter,
    read_outcomes_csv,
    read_summary_csv,
    summarize,
    write_outcomes_csv,
    write_summary_csv,
)
from fcw_ros.core.testing import generate_cases


@pytest.fixture(scope='module')
def records() -> list[OutcomeRecord]:
    """36 records of one generated (synthetic) case."""
    return evaluate_case(generate_cases(1, seed=3)[0], PAPER_GRID)


def _renamed(records: list[OutcomeRecord], case_id: str) -> list[OutcomeRecord]:
    return [dataclasses.replace(r, case_id=case_id) for r in records]


# --------------------------------------------------------------------------- checks

def test_a_file_where_a_directory_is_expected(tmp_path: Path) -> None:
    blocker = tmp_path / 'file'
    blocker.write_text('x')
    with pytest.raises(OutputError, match='it is a file, not a directory') as info:
        check_output_dir(blocker)
    assert info.value.path == str(blocker)
    with pytest.raises(OutputError, match=f'{blocker} is a file, not a directory'):
        check_output_dir(blocker / 'sub' / 'deeper')
    with pytest.raises(OutputError, match=f'{blocker} is a file, not a directory'):
        check_output_file(blocker / 'out.csv')


def test_a_directory_where_a_file_is_expected(tmp_path: Path) -> None:
    with pytest.raises(OutputError, match='it is a directory'):
        check_output_file(tmp_path)
    with pytest.raises(OutputError, match='it is a directory'), atomic_output(tmp_path) as h:
        h.write('never')


def test_a_dangling_link(tmp_path: Path) -> None:
    link = tmp_path / 'link'
    link.symlink_to(tmp_path / 'nowhere' / 'x')
    with pytest.raises(OutputError, match='dangling symbolic link'):
        check_output_dir(link)
    with pytest.raises(OutputError, match='dangling symbolic link'):
        check_output_file(link)


def test_missing_parents_are_fine_and_nothing_is_created(tmp_path: Path) -> None:
    assert check_output_dir(tmp_path / 'a' / 'b') == tmp_path / 'a' / 'b'
    assert check_output_file(tmp_path / 'c' / 'd.csv') == tmp_path / 'c' / 'd.csv'
    assert not list(tmp_path.iterdir())


def test_read_only_file_system(read_only_dir: Path) -> None:
    for check, path in ((check_output_dir, read_only_dir), (check_output_dir, read_only_dir / 'x'),
                        (check_output_file, read_only_dir / 'x.csv')):
        with pytest.raises(OutputError, match='read-only file system') as info:
            check(path)
        assert str(path) in str(info.value)


def test_no_permission(tmp_path: Path) -> None:
    locked = tmp_path / 'locked'
    locked.mkdir(mode=0o500)
    if os.access(locked, os.W_OK):
        pytest.skip('running as root: permissions do not stop writing here')
    with pytest.raises(OutputError, match='no permission'):
        check_output_file(locked / 'x.csv')


# --------------------------------------------------------------------------- whole files

def test_atomic_output_on_a_full_disk_keeps_the_earlier_file(small_disk: Path) -> None:
    target = small_disk / 'summary.csv'
    target.write_text('earlier\n')
    with pytest.raises(OutputError, match='No space left on device') as info, \
            atomic_output(target) as handle:
        for _ in range(100):
            handle.write('x' * 4096)
    assert 'the earlier file is unchanged' in str(info.value)
    assert target.read_text() == 'earlier\n'
    assert [p.name for p in small_disk.iterdir()] == ['summary.csv'], 'temporary file left'


def test_atomic_path_keeps_the_suffix_and_reports_a_full_disk(small_disk: Path) -> None:
    """For writers that take a file name and choose the format by its suffix."""
    target = small_disk / 'movie.gif'
    with atomic_path(target) as partial:
        assert partial.suffix == '.gif' and partial.parent == small_disk
        partial.write_bytes(b'GIF89a')
    assert target.read_bytes() == b'GIF89a'
    with pytest.raises(OutputError, match='No space left on device') as info, \
            atomic_path(target) as partial:
        partial.write_bytes(b'x' * 200_000)
    assert 'the earlier file is unchanged' in str(info.value)
    assert target.read_bytes() == b'GIF89a'
    assert [p.name for p in small_disk.iterdir()] == ['movie.gif'], 'temporary file left'


def test_atomic_output_other_errors_pass_through(tmp_path: Path) -> None:
    target = tmp_path / 'x.txt'
    with pytest.raises(KeyError), atomic_output(target) as handle:
        handle.write('half')
        raise KeyError('not a disk error')
    assert not list(tmp_path.iterdir())


def test_a_device_is_written_in_place(tmp_path: Path) -> None:
    """A character device (here a node of /dev/full's kind, made in tmp_path) is written in
    place, not replaced by a regular file: its disk-full error is reported."""
    device = tmp_path / 'full'
    try:
        os.mknod(device, stat.S_IFCHR | 0o666, os.makedev(1, 7))
    except (PermissionError, OSError) as exc:
        pytest.skip(f'cannot make a device node here ({exc})')
    check_output_file(device)
    with pytest.raises(OutputError, match='No space left on device'), \
            atomic_output(device) as handle:
        handle.write('x' * 100_000)
    assert stat.S_ISCHR(device.stat().st_mode)


def test_summary_and_outcomes_on_a_full_disk(small_disk: Path,
                                            records: list[OutcomeRecord]) -> None:
    many = [r for i in range(60) for r in _renamed(records, f'C{i:03d}')]
    path = small_disk / 'outcomes.csv'
    write_outcomes_csv(path, many[:36])
    before = path.read_bytes()
    with pytest.raises(OutputError, match='No space left on device'):
        write_outcomes_csv(path, many)
    assert path.read_bytes() == before
    rows = summarize(many[:36])
    write_summary_csv(small_disk / 'summary.csv', rows)
    assert read_summary_csv(small_disk / 'summary.csv') == rows


# --------------------------------------------------------------------------- incremental

def test_outcome_writer_on_a_full_disk_keeps_whole_rows(small_disk: Path,
                                                        records: list[OutcomeRecord]) -> None:
    path = small_disk / 'outcomes.csv'
    written: list[OutcomeRecord] = []
    writer = OutcomeWriter(path)
    with pytest.raises(OutputError, match='No space left on device') as info:
        for i in range(1000):
            case = _renamed(records, f'CASE-{i:04d}')
            writer.write(case)
            written.extend(case)
    writer.close()
    assert 'the rows written before the error are complete and readable' in str(info.value)
    assert written, 'the disk was full before the first case'
    assert read_outcomes_csv(path) == written
    with pytest.raises(ValueError, match='closed'):
        writer.write(records)


@pytest.mark.parametrize('as_columns', [False, True], ids=['records', 'columns'])
def test_a_batch_of_cases_on_a_full_disk_keeps_the_whole_cases_that_fit(
        small_disk: Path, records: list[OutcomeRecord], as_columns: bool) -> None:
    """One write of many cases (the graph and the core hand the writer batches): the disk
    is full in the middle of it, and the cases of the batch that still fit stay, whole."""
    path = small_disk / 'outcomes.csv'
    batch = [r for i in range(200) for r in _renamed(records, f'CASE-{i:04d}')]
    writer = OutcomeWriter(path)
    with pytest.raises(OutputError, match='No space left on device'):
        writer.write(OutcomeColumns.from_records(batch) if as_columns else batch)
    writer.close()
    kept = read_outcomes_csv(path)
    assert kept, 'some cases of the batch fit on the disk'
    assert len(kept) % len(records) == 0, 'only whole cases are kept'
    assert kept == batch[:len(kept)]


def test_outcome_writer_refuses_a_read_only_directory(read_only_dir: Path) -> None:
    with pytest.raises(OutputError, match='Read-only file system'):
        OutcomeWriter(read_only_dir / 'outcomes.csv')
