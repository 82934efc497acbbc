# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""FCW warning (SPEC.md section 3) and driver brake onset (SPEC section 4) on their own."""

from __future__ import annotations

import numpy as np
import pytest

from case_builders import longitudinal, times
from fcw_ros.core.driver import brake_command
from fcw_ros.core.errors import ParameterError
from fcw_ros.core.fcw import warn, warn_many
from fcw_ros.core.models import ModelConfig
from fcw_ros.core.params import DEFAULT_DECEL_MPS2, PAPER_GRID, ParamGrid


@pytest.mark.parametrize('trigger', [0.5, 1.7, 2.0, 2.3, 2.6, 4.99])
def test_warning_at_trigger_when_always_seen(trigger: float) -> None:
    t = times(5.0)
    warning = warn(t, np.ones_like(t, dtype=bool), trigger)
    assert warning.warning_time_s == pytest.approx(-trigger, abs=1e-9)
    assert warning.delay_s == pytest.approx(0.0, abs=1e-9)
    assert warning.trigger_ttc_s == trigger


@pytest.mark.parametrize('trigger, expected', [(1.704, -1.70), (1.706, -1.71), (1.7, -1.70),
                                               (0.011, -0.01), (0.004, None)])
def test_trigger_sample_within_half_a_step(trigger: float, expected: float | None) -> None:
    """The first sample counted is the one within dt/2 of -T; t = 0 never counts."""
    t = times(3.0)
    warning = warn(t, np.ones_like(t, dtype=bool), trigger)
    if expected is None:
        assert warning.warning_time_s is None and warning.delay_s is None
    else:
        assert warning.warning_time_s == pytest.approx(expected, abs=1e-9)
        assert warning.delay_s == pytest.approx(expected + trigger, abs=1e-9)


def test_warning_delayed_until_detected() -> None:
    t = times(5.0)
    seen = t >= -1.23 - 1e-9
    warning = warn(t, seen, 2.6)
    assert warning.warning_time_s == pytest.approx(-1.23, abs=1e-9)
    assert warning.delay_s == pytest.approx(2.6 - 1.23, abs=1e-9)
    # seen before -T and lost at -T: a gap, then seen again
    gap = (t < -3.0) | (t > -0.4)
    assert warn(t, gap, 2.0).warning_time_s == pytest.approx(-0.39, abs=1e-9)


def test_no_warning_if_only_seen_before_trigger_or_at_impact() -> None:
    t = times(5.0)
    assert warn(t, t < -2.0 - 1e-9, 2.0).warning_time_s is None
    assert warn(t, t >= -1e-9, 2.0).warning_time_s is None
    assert warn(t, np.zeros_like(t, dtype=bool), 2.0).delay_s is None


def test_track_shorter_than_trigger() -> None:
    """The search starts at the first sample; the delay is then positive."""
    t = times(1.0)
    warning = warn(t, np.ones_like(t, dtype=bool), 2.6)
    assert warning.warning_time_s == pytest.approx(-1.0)
    assert warning.delay_s == pytest.approx(1.6)


@pytest.mark.parametrize('trigger', [0.0, -1.0, float('nan')])
def test_bad_trigger(trigger: float) -> None:
    t = times(1.0)
    with pytest.raises(ParameterError, match='trigger'):
        warn(t, np.ones_like(t, dtype=bool), trigger)


def test_brake_onset_and_reasons_on_their_boundaries() -> None:
    case = longitudinal(12.0, 4.0, original_brake_time=-1.1)
    t = case.t
    always = np.ones_like(t, dtype=bool)
    # t_b = -1.7 + 0.6 = -1.1 exactly at the original brake: original_brake_earlier
    cmd = brake_command(case, warn(t, always, 1.7), 0.6, DEFAULT_DECEL_MPS2)
    assert cmd.brake_time_s == -1.1 and cmd.reason == 'original_brake_earlier'
    # one step earlier the warned driver is first
    cmd = brake_command(case, warn(t, always, 1.71), 0.6, DEFAULT_DECEL_MPS2)
    assert cmd.brake_time_s == pytest.approx(-1.11, abs=1e-9) and cmd.reason == ''
    assert cmd.applies and cmd.decel_mps2 == DEFAULT_DECEL_MPS2 and cmd.reaction_s == 0.6
    # t_b = -0.6 + 0.6 = 0: brake_after_impact (checked before the original brake)
    cmd = brake_command(case, warn(t, always, 0.6), 0.6, DEFAULT_DECEL_MPS2)
    assert cmd.brake_time_s == 0.0 and cmd.reason == 'brake_after_impact'
    cmd = brake_command(case, warn(t, always, 0.61), 0.6, DEFAULT_DECEL_MPS2)
    assert cmd.reason == 'original_brake_earlier'
    none = brake_command(case, warn(t, ~always, 2.0), 0.9, DEFAULT_DECEL_MPS2)
    assert none.brake_time_s is None and none.reason == 'not_detected' and not none.applies


def test_brake_onset_is_warning_plus_reaction() -> None:
    case = longitudinal(12.0, 4.0)
    seen = case.t >= -0.87 - 1e-9
    for trigger in PAPER_GRID.triggers_s:
        warning = warn(case.t, seen, trigger)
        for reaction in PAPER_GRID.reactions_s:
            cmd = brake_command(case, warning, reaction, 5.0)
            assert warning.warning_time_s is not None and cmd.brake_time_s is not None
            assert cmd.brake_time_s == pytest.approx(warning.warning_time_s + reaction, abs=1e-9)
            assert cmd.reason == ('' if cmd.brake_time_s < 0 else 'brake_after_impact')


@pytest.mark.parametrize('reaction, decel, name', [(-0.1, 5.0, 'reaction_s'),
                                                   (0.6, 0.0, 'brake.decel_mps2'),
                                                   (0.6, float('inf'), 'brake.decel_mps2')])
def test_bad_driver_parameters(reaction: float, decel: float, name: str) -> None:
    case = longitudinal(12.0, 4.0)
    warning = warn(case.t, np.ones_like(case.t, dtype=bool), 2.0)
    with pytest.raises(ParameterError) as info:
        brake_command(case, warning, reaction, decel)
    assert info.value.name == name


def test_paper_grid_order() -> None:
    combos = PAPER_GRID.validate().combinations()
    assert len(combos) == len(PAPER_GRID) == 36
    assert combos[0] == (30.0, 1.7, 0.6) and combos[1] == (30.0, 1.7, 0.9)
    assert combos[3] == (30.0, 2.0, 0.6) and combos[12] == (50.0, 1.7, 0.6)
    assert combos[-1] == (70.0, 2.6, 1.2)
    assert PAPER_GRID.base.brake_decel_mps2 == pytest.approx(0.8 * 9.81)
    assert PAPER_GRID.base.sensor_range_m == 50.0


@pytest.mark.parametrize('kwargs, name', [
    ({'fovs_deg': ()}, 'fovs_deg'),
    ({'triggers_s': (2.0, 2.0)}, 'triggers_s'),
    ({'reactions_s': (-1.0,)}, 'reactions_s[0]'),
    ({'base': ModelConfig(brake_decel_mps2=-3.0)}, 'brake.decel_mps2'),
    ({'base': ModelConfig(sensor_visibility='all')}, 'sensor.visibility'),
    ({'base': ModelConfig(sensor_range_m=0.0)}, 'sensor.range_m'),
])
def test_bad_grid(kwargs: dict[str, object], name: str) -> None:
    base: dict[str, object] = {'fovs_deg': (30.0,), 'triggers_s': (2.0,), 'reactions_s': (0.9,)}
    base.update(kwargs)
    with pytest.raises(ParameterError) as info:
        ParamGrid(**base).validate()  # type: ignore[arg-type]
    assert info.value.name == name


def test_warn_many_equals_warn() -> None:
    t = times(4.0)
    rng = np.random.default_rng(3)
    triggers = [0.05, 0.5, 1.7, 1.704, 1.706, 2.6, 3.99, 4.5]
    for density in (0.0, 0.02, 0.3, 1.0):
        detected = rng.random(t.shape) < density
        assert warn_many(t, detected, triggers) == [warn(t, detected, tr) for tr in triggers]


def test_brake_onsets_is_the_one_onset_rule() -> None:
    """core.driver.brake_onsets by hand: the earlier of driver and AEB (the driver on a
    tie), then no onset, onset at or after 0, original brake at or before it (SPEC 4, M3)."""
    from fcw_ros.core.driver import brake_onsets, REASONS

    nan = float('nan')
    case = longitudinal(12.0, 4.0, original_brake_time=-0.5)
    driver = np.array([-1.2, -1.2, nan, nan, 0.1, -0.4, -0.8])
    aeb = np.array([-1.5, -1.2, -0.9, nan, nan, nan, -0.3])
    found = brake_onsets(case, driver, aeb, ['', '', '', 'no_threat_predicted', '', '', ''],
                         decel=DEFAULT_DECEL_MPS2)
    np.testing.assert_array_equal(found.onsets, [-1.5, -1.2, -0.9, nan, 0.1, -0.4, -0.8])
    assert found.from_aeb.tolist() == [True, False, True, False, False, False, False]
    assert [REASONS[r] for r in found.reason] == [
        '', '', '', 'no_threat_predicted', 'brake_after_impact', 'original_brake_earlier', '']
    assert found.live.tolist() == [True, True, True, False, False, False, True]
    assert found.source_codes.tolist() == [2, 1, 2, 0, 1, 1, 1]
    assert not found.a0.any()
    # the scalar stage is the same rule for one entry
    command = brake_command(case, warn(case.t, np.ones_like(case.t, dtype=bool), 0.5), 0.1,
                            DEFAULT_DECEL_MPS2)
    assert (command.brake_time_s, command.reason) == (-0.4, 'original_brake_earlier')


@pytest.mark.parametrize('assist', [False, True])
def test_fixed_onsets_of_many_entries_equal_each_entry_alone(assist: bool) -> None:
    """pipeline.fixed_onsets (the driver_model node's call for every entry of a case at
    once, entry outer, reaction inner) gives, element for element, what brake_onsets gives
    for each (entry, reaction) on its own: t_w + DR, the earlier AEB onset, the reasons."""
    from fcw_ros.core.driver import brake_onsets, driver_onset
    from fcw_ros.core.models.pipeline import CaseWork, fixed_onsets

    case = longitudinal(12.0, 4.0, original_brake_time=-0.6)
    config = ModelConfig().replace({'driver.assist': assist, 'brake.model': 'ramp'})
    warnings = [-2.31, None, -1.05, -0.2, None, -0.71]
    reasons = ['', 'not_detected', '', '', 'no_threat_predicted', '']
    aebs = [None, -0.9, -1.4, None, None, -0.7]
    reactions = [0.0, 0.4, 1.1]
    found = fixed_onsets(CaseWork(case), config, warnings, reasons, aebs, reactions)
    k = 0
    for t_w, why, aeb in zip(warnings, reasons, aebs, strict=True):
        for reaction in reactions:
            one = brake_onsets(case, np.array([driver_onset(t_w, reaction)]),
                               None if aeb is None else aeb, why,
                               decel=DEFAULT_DECEL_MPS2, assist=assist, ramp=True)
            np.testing.assert_array_equal(found.onsets[k], one.onsets[0])
            assert (found.reason[k], found.from_aeb[k], found.live[k], found.a0[k]) == (
                one.reason[0], one.from_aeb[0], one.live[0], one.a0[0])
            k += 1
    assert k == found.onsets.shape[0] == 18
    assert found.from_aeb.any() and found.live.any() and not found.live.all()
