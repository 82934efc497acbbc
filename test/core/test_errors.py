# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The project's errors cross a process boundary whole (a graph worker sends its error to
the sweep that started it): class, message and fields survive pickling."""

from __future__ import annotations

import pickle
import re

import pytest

from fcw_ros.core.errors import CaseError, FcwError, FormatError, OutputError, ParameterError


@pytest.mark.parametrize('error', [
    FcwError('plain'),
    CaseError('C-1', 'car.track.speed', 'negative', source='cases.jsonl:3'),
    ParameterError('sensor.range_m', 'must be > 0'),
    FormatError('bag/bag_0.mcap', 'damaged from byte 12', line=4, field='topic'),
    OutputError('out/outcomes.csv', 'No space left on device', kept='its first 10 rows'),
])
def test_an_error_pickles_with_its_class_message_and_fields(error: FcwError) -> None:
    back = pickle.loads(pickle.dumps(error))
    assert type(back) is type(error)
    assert str(back) == str(error) and back.args == error.args
    assert vars(back) == vars(error)
    with pytest.raises(type(error), match=re.escape(str(error))):
        raise back
