# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The sweep's bags are zstd-compressed chunk by chunk: mcap, rosbags and the project's
damaged-bag reader read them back, whole and damaged."""

from __future__ import annotations

from pathlib import Path

import pytest

pytest.importorskip('rclpy')
from mcap.reader import make_reader
from rclpy.serialization import serialize_message
from rosbags.highlevel import AnyReader

from fcw_ros.core.errors import FormatError
from fcw_ros.io import bag as bagio
from fcw_ros.io.mcap_scan import add_chunk_crcs, scan_mcap
from msg_builders import case_to_scenario
from nodes_helpers import small_cases

N_MESSAGES = 120   # several 1 MiB chunks of scenario messages


def _write(path: Path, **options: str) -> list[bytes]:
    cases = small_cases(4)
    written = []
    with bagio.BagRecorder(path, {bagio.SCENARIO_TOPIC: bagio.FCW_TOPICS[bagio.SCENARIO_TOPIC]},
                           **options) as bag:
        for i in range(N_MESSAGES):
            raw = serialize_message(case_to_scenario(cases[i % 4], index=i, count=N_MESSAGES))
            bag.write(bagio.SCENARIO_TOPIC, raw, 1000 + i)
            written.append(raw)
    return written


def _chunk_compressions(mcap: Path) -> list[str]:
    with open(mcap, 'rb') as handle:
        summary = make_reader(handle).get_summary()
    assert summary is not None
    return [index.compression for index in summary.chunk_indexes]


def test_default_bag_is_zstd_and_every_reader_reads_it(tmp_path: Path) -> None:
    written = _write(tmp_path / 'bag')
    mcap = tmp_path / 'bag' / 'bag.mcap'
    kinds = _chunk_compressions(mcap)
    assert len(kinds) >= 3 and set(kinds) == {'zstd'}
    with open(mcap, 'rb') as handle:
        assert [m.data for _, _, m in make_reader(handle).iter_messages()] == written
    with AnyReader([tmp_path / 'bag']) as reader:
        assert [bytes(raw) for _, _, raw in reader.messages()] == written
        assert [reader.deserialize(raw, c.msgtype).index for c, _, raw in
                reader.messages()] == list(range(N_MESSAGES))
    scan = scan_mcap(mcap)
    assert scan.damage is None and [m.data for m in scan.messages] == written
    contents = bagio.read_bag(tmp_path / 'bag')
    assert contents.complete and not contents.problems
    assert [m.message.index for m in contents.messages] == list(range(N_MESSAGES))
    # a fifth of the uncompressed size or less for these messages
    # (rclpy leaves CDR padding bytes unset: each bag is compared with its own messages)
    plain = _write(tmp_path / 'plain', compression='')
    plain_mcap = tmp_path / 'plain' / 'plain.mcap'
    assert set(_chunk_compressions(plain_mcap)) == {''}
    assert [m.data for m in scan_mcap(plain_mcap).messages] == plain
    assert mcap.stat().st_size * 5 < plain_mcap.stat().st_size


def test_damaged_compressed_bag_keeps_the_whole_chunks(tmp_path: Path) -> None:
    written = _write(tmp_path / 'bag')
    mcap = tmp_path / 'bag' / 'bag.mcap'
    data = mcap.read_bytes()
    with open(mcap, 'rb') as handle:
        summary = make_reader(handle).get_summary()
    assert summary is not None
    chunks = sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset)
    # cut in the middle of the second chunk: the first chunk's messages stay
    second = chunks[1]
    cut = tmp_path / 'cut.mcap'
    cut.write_bytes(data[:second.chunk_start_offset + second.chunk_length // 2])
    contents = bagio.read_bag(cut)
    kept = [m.message.index for m in contents.messages]
    assert contents.problems and not contents.complete
    assert kept and kept == list(range(len(kept)))
    assert len(kept) < N_MESSAGES
    # a changed byte inside the compressed data of the second chunk: that chunk is lost
    # (reported), the chunks before and after it are read
    flipped = bytearray(data)
    flipped[second.chunk_start_offset + second.chunk_length // 2] ^= 0xFF
    bad = tmp_path / 'flipped.mcap'
    bad.write_bytes(bytes(flipped))
    scan = scan_mcap(bad)
    assert scan.damage is not None and scan.n_bad_chunks == 1
    got = [m.data for m in scan.messages]
    assert got and set(got) <= set(written) and len(got) < N_MESSAGES
    after = bagio.read_bag(bad)
    assert after.problems
    indices = [m.message.index for m in after.messages]
    assert indices[-1] == N_MESSAGES - 1 and len(indices) < N_MESSAGES


def test_unknown_compression_is_refused(tmp_path: Path) -> None:
    with pytest.raises(FormatError, match='unknown chunk compression'):
        bagio.BagRecorder(tmp_path / 'b', compression='gzip')
    assert not (tmp_path / 'b').exists()


def _chunk_crcs(mcap: Path) -> list[int]:
    """The CRC field of every chunk, in file order."""
    with open(mcap, 'rb') as handle:
        summary = make_reader(handle).get_summary()
    assert summary is not None
    data = mcap.read_bytes()
    return [int.from_bytes(data[c.chunk_start_offset + 9 + 24:c.chunk_start_offset + 9 + 28],
                           'little')
            for c in sorted(summary.chunk_indexes, key=lambda c: c.chunk_start_offset)]


@pytest.mark.parametrize('compression', ['zstd', ''])
def test_the_crcs_taken_as_chunks_are_written_are_those_of_their_records(
        tmp_path: Path, compression: str) -> None:
    _write(tmp_path / 'bag', compression=compression)
    mcap = tmp_path / 'bag' / 'bag.mcap'
    crcs = _chunk_crcs(mcap)
    assert len(crcs) >= 3 and all(crcs)
    with open(mcap, 'rb') as handle:   # mcap's own reader checks every chunk's CRC
        assert sum(1 for _ in make_reader(handle, validate_crcs=True).iter_messages()) \
            == N_MESSAGES
    # computed from the file (each chunk read back and decompressed): the same bytes
    written = mcap.read_bytes()
    assert add_chunk_crcs(mcap) == len(crcs) and mcap.read_bytes() == written
    # a list that does not fit the file's chunks is not used
    assert add_chunk_crcs(mcap, [1, 2]) == len(crcs) and mcap.read_bytes() == written
    assert add_chunk_crcs(mcap, [0] * len(crcs)) == len(crcs) and _chunk_crcs(mcap) == \
        [0] * len(crcs)


def test_parts_join_into_one_bag_read_file_by_file(tmp_path: Path) -> None:
    bag = tmp_path / 'bag'
    bag.mkdir()
    topic = bagio.SCENARIO_TOPIC
    cases = small_cases(4)
    parts, expected = [bag / 'part_0', bag / 'part_1', bag / 'part_2'], []
    for k, part in enumerate(parts[:2]):
        with bagio.BagRecorder(part, {topic: bagio.FCW_TOPICS[topic]}) as recorder:
            for i in range(3):   # the second part's times overlap the first's
                recorder.write(topic, serialize_message(case_to_scenario(
                    cases[k * 2 + i % 2], index=i, count=3)), 1000 + 10 * i + k)
                expected.append((k, i))
    assert bagio.join_bag_parts(bag, parts) == 6   # part_2 was never written: left out
    assert sorted(p.name for p in bag.iterdir()) == ['bag_0.mcap', 'bag_1.mcap',
                                                     'metadata.yaml']
    contents = bagio.read_bag(bag)
    assert contents.problems == [] and contents.complete
    assert [m.message.index for m in contents.messages] == [i for _, i in expected]
    assert [m.timestamp_ns for m in contents.messages] == [1000, 1010, 1020, 1001, 1011, 1021]
    with AnyReader([bag]) as reader:
        assert reader.message_count == 6 and sum(1 for _ in reader.messages()) == 6


def test_a_part_cut_short_is_joined_and_read_to_its_last_whole_chunk(
        tmp_path: Path) -> None:
    bag = tmp_path / 'bag'
    bag.mkdir()
    _write(bag / 'part_0')
    _write(bag / 'part_1')
    (bag / 'part_1' / 'metadata.yaml').unlink()   # as if its process was killed ...
    mcap = bag / 'part_1' / 'part_1.mcap'
    data = mcap.read_bytes()
    mcap.write_bytes(data[:len(data) * 2 // 3])   # ... while it wrote: no summary, a cut chunk
    assert bagio.join_bag_parts(bag, [bag / 'part_0', bag / 'part_1']) == N_MESSAGES
    contents = bagio.read_bag(bag)
    kept = len(contents.messages) - N_MESSAGES   # of the cut file: its whole chunks
    assert 0 < kept < N_MESSAGES and not contents.complete
    assert len(contents.problems) == 1 and 'bag_1.mcap' in str(contents.problems[0])
    assert 'damaged from byte' in str(contents.problems[0])


@pytest.mark.parametrize('head', [b'', b'\x89MCA'])
def test_a_part_killed_before_its_first_bytes_is_left_out(tmp_path: Path, head: bytes
                                                          ) -> None:
    """A worker killed as its writer opened the file leaves no MCAP magic in it (nothing,
    or part of it): that part is left out, and the joined bag reads without it."""
    bag = tmp_path / 'bag'
    bag.mkdir()
    _write(bag / 'part_0')
    (bag / 'part_1').mkdir()
    (bag / 'part_1' / 'part_1.mcap').write_bytes(head)
    assert bagio.join_bag_parts(bag, [bag / 'part_0', bag / 'part_1']) == N_MESSAGES
    assert sorted(p.name for p in bag.iterdir()) == ['bag_0.mcap', 'metadata.yaml']
    contents = bagio.read_bag(bag)
    assert contents.problems == [] and len(contents.messages) == N_MESSAGES
