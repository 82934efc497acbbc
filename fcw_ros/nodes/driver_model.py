# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The ``driver_model`` node: per warning and reaction time, the brake command.

Subscribes to ``/fcw/warnings`` and to ``/fcw/scenario`` (the original brake time of the
case decides ``original_brake_earlier``; the case is kept by id until its warnings come)
and publishes one ``fcw_msgs/BrakeCommands`` per case on ``/fcw/brake_commands``
(SPEC.md section 4): for every warning (FOV, trigger) and every configured reaction time (or
each reaction bin or draw of a distribution, SPEC-models M4, or of the looming model, M11),
the core's :func:`fcw_ros.core.models.pipeline.fixed_onsets` (fixed reaction times: every
entry of a case in one call) or :func:`~fcw_ros.core.models.pipeline.bin_onsets` (the bins
of a distribution) gives the onset and whether it applies
(:func:`fcw_ros.core.driver.brake_onsets`: the one onset rule of the core), with
its probability, reaction model and initial deceleration (``driver.assist``, M5); the
evaluator merges the bins with the core's ``bin_rows``.
"""

from __future__ import annotations

from collections.abc import Sequence
import math
from typing import Any

from fcw_msgs.msg import BrakeCommands, Warnings
from fcw_ros.core.case import Case
from fcw_ros.core.driver import BRAKE_SOURCES, REASONS
from fcw_ros.core.errors import CaseError
from fcw_ros.core.fcw import Warning
from fcw_ros.core.models import ModelConfig, parse_value
from fcw_ros.core.models.pipeline import (
    bin_onsets,
    Bins,
    CaseWork,
    Decision,
    effective_decel,
    fixed_onsets,
    reaction_bins,
)
from fcw_ros.core.params import check_reaction, PAPER_GRID
from fcw_ros.io.bag import BRAKE_COMMANDS_TOPIC, SCENARIO_TOPIC, WARNINGS_TOPIC
from fcw_ros.io.messages import (
    decode_warnings,
    encode_brake_command_columns,
    grid_rows,
    python_values,
    warnings_from_msg,
)
from fcw_ros.nodes.interface import NodeInterface
from fcw_ros.nodes.joining import CaseJoiningNode
from fcw_ros.nodes.model_keys import axis_points, GRID_PARAM, model_config, model_key_params
from fcw_ros.nodes.parameters import float_list, FRAME_ID_PARAM, Param, QOS_DEPTH_PARAM
from fcw_ros.nodes.run import run_node

__all__ = ['DRIVER_PARAMS', 'DriverModelNode', 'INTERFACE', 'main']

#: The SPEC-models keys of the driver_model node.
DRIVER_KEYS = ('driver.reaction', 'driver.integration', 'driver.model', 'driver.assist',
               'brake.model', 'brake.decel_mps2', 'brake.jerk_mps3')

DRIVER_PARAMS = (
    Param('reactions_s', list(PAPER_GRID.reactions_s),
          'Driver reaction times DR (s): brake onset t_b = t_w + DR.',
          check=lambda v: float_list('reactions_s', v, check_reaction),
          constraints='each >= 0, no duplicates'),
    *model_key_params(*DRIVER_KEYS),
    GRID_PARAM,
    FRAME_ID_PARAM,
    QOS_DEPTH_PARAM,
)

INTERFACE = NodeInterface(
    'driver_model',
    'per warning and reaction time, the brake command of the warned driver (SPEC.md section 4): '
    'onset t_w + DR and deceleration, or why braking changes nothing (not detected, brake '
    'after impact, original brake earlier). The scenario gives the original brake time.',
    subscribes=((WARNINGS_TOPIC, 'fcw_msgs/msg/Warnings'),
                (SCENARIO_TOPIC, 'fcw_msgs/msg/Scenario')),
    publishes=((BRAKE_COMMANDS_TOPIC, 'fcw_msgs/msg/BrakeCommands'),),
    params=DRIVER_PARAMS, config='config/driver.yaml',
    example='reactions_s:="[0.9]"')


class DriverModelNode(CaseJoiningNode):
    """Warnings (and the scenario) in, brake commands (one per warning and DR) out.

    :param node_name: node name (default ``driver_model``)
    :param kwargs: passed to :class:`rclpy.node.Node`
    """

    def __init__(self, node_name: str = 'driver_model', **kwargs: Any):
        super().__init__(node_name, DRIVER_PARAMS, **kwargs)
        self._connect(('warnings', Warnings, WARNINGS_TOPIC, self.on_warnings),
                      (BrakeCommands, BRAKE_COMMANDS_TOPIC))
        # the rules across keys (a noisy looming driver needs driver.integration mc:N,SEED)
        # refused at start-up, naming the key
        for _, point in axis_points(self.p['grid'], DRIVER_KEYS)[1]:
            self._config(point)

    def on_warnings(self, raw: bytes) -> None:
        """Store the (serialised) warnings of one case; processed once the case is there."""
        try:
            msg = decode_warnings(raw)
            warnings = warnings_from_msg(msg)
        except (CaseError, ValueError) as exc:
            self.get_logger().error(f'skipping malformed warnings: {exc}')
            return
        n = len(warnings)
        reasons = list(msg.reason) if len(msg.reason) == n else [''] * n
        aeb = ([float(t) if brakes else None for brakes, t in zip(
                    python_values(msg.aeb_brakes), python_values(msg.aeb_brake_time),
                    strict=True)]
               if len(msg.aeb_brakes) == n and len(msg.aeb_brake_time) == n else [None] * n)
        try:
            rows = grid_rows(msg, n)
        except CaseError as exc:
            self.get_logger().error(f'skipping malformed warnings: {exc}')
            return
        keys = tuple(str(k) for k in msg.grid_keys)
        self._join(msg.case_id, 'warnings', (warnings, reasons, aeb, keys, rows))

    def _join(self, case_id: str, part: str, value: Any) -> None:
        parts = self._pending.add(case_id, part, value)
        if parts is not None:
            self._respond(parts['case'], *parts['warnings'])

    def _respond(self, case: Case, warnings: list[tuple[float, Warning]],
                 reasons: list[str], aeb_onsets: list[float | None],
                 upstream_keys: tuple[str, ...] = (),
                 upstream_rows: Sequence[tuple[str, ...]] = ()) -> None:
        """Decode -> stage -> encode: the brake command of every warning entry and reaction
        bin, by the core's :func:`~fcw_ros.core.models.pipeline.bin_onsets` (SPEC 4; with an
        AEB onset in the entry, SPEC-models M3, the earlier of the driver's and the AEB's,
        the driver on a tie, its source ``aeb`` or ``driver``).
        """
        reactions = self.p['reactions_s']   # each passed check_reaction (DRIVER_PARAMS)
        # an axis of a driver key already expanded upstream (brake.decel_mps2 by the fcw node,
        # for the AEB's brake threat number) comes with each entry's row, not again here
        inherited = [(i, key) for i, key in enumerate(upstream_keys) if key in DRIVER_KEYS]
        keys, points = axis_points(self.p['grid'], [key for key in DRIVER_KEYS
                                                    if key not in upstream_keys])
        rows_in = list(upstream_rows) or [()] * len(warnings)
        settings: dict[tuple[str, ...], list[tuple[float, float | None, ModelConfig]]] = {}

        def settings_of(row: tuple[str, ...]) -> list[tuple[float, float | None, ModelConfig]]:
            """(decel, jerk, config) of each point, with the row's inherited values."""
            upstream = tuple(row[i] for i, _ in inherited)
            found = settings.get(upstream)
            if found is None:
                given = {key: parse_value(key, text) for (_, key), text in
                         zip(inherited, upstream, strict=True)}
                found = []
                for _, own in points:
                    point = {**given, **own}
                    # passed check_value / check_decel; capped by the case's friction (M5)
                    decel = effective_decel(case, model_config({'brake.decel_mps2': point.get(
                        'brake.decel_mps2', self.p['brake.decel_mps2'])}))
                    # SPEC-models M5: the ramp's jerk travels to the evaluator (None: ideal)
                    jerk = (point.get('brake.jerk_mps3', self.p['brake.jerk_mps3'])
                            if point.get('brake.model', self.p['brake.model']) == 'ramp'
                            else None)
                    found.append((decel, jerk, self._config(point)))
                settings[upstream] = found
            return found

        # every (entry, point) of the message in order: (fov, warning, reason, aeb onset,
        # row, texts, (decel, jerk, config))
        entries = [(fov, warning, reason, aeb, row, texts, setting)
                   for (fov, warning), reason, aeb, row in zip(
                       warnings, reasons, aeb_onsets, rows_in, strict=True)
                   for (texts, _), setting in zip(points, settings_of(row), strict=True)]
        work = CaseWork(case)   # the case's shared work (the looming stimulus, ...)
        # fixed reaction times (one bin each): the onsets of all entries of one setting by
        # one core call (fixed_onsets, core.driver.brake_onsets); entry outer, DR inner
        is_fixed: dict[int, bool] = {}   # per setting (config object)
        groups: dict[int, list[int]] = {}   # fixed setting -> its entries
        for i, entry in enumerate(entries):
            config = entry[6][2]
            key = id(config)
            if key not in is_fixed:
                is_fixed[key] = reaction_bins(work, config, None) is None
            if is_fixed[key]:
                groups.setdefault(key, []).append(i)
        at: dict[int, tuple[Any, int]] = {}   # entry -> (the setting's onset lists, offset)
        for members in groups.values():
            config = entries[members[0]][6][2]
            found = fixed_onsets(work, config,
                                 [entries[i][1].warning_time_s for i in members],
                                 [entries[i][2] for i in members],
                                 [entries[i][3] for i in members], reactions)
            lists = (found.onsets.tolist(), [REASONS[c] for c in found.reason.tolist()],
                     [BRAKE_SOURCES[c] for c in found.source_codes.tolist()],
                     found.a0.tolist())
            for position, i in enumerate(members):
                at[i] = (lists, position * len(reactions))
        fovs, triggers, reaction_col, onset_col, decels, why_col = [], [], [], [], [], []
        sources, rows, warned, jerks, probabilities, models, a0s = [], [], [], [], [], [], []
        for i, (fov, warning, reason, aeb, row, texts, (decel, jerk, config)) in enumerate(
                entries):
            full_row = row + texts
            found_at = at.get(i)
            if found_at is not None:   # fixed reaction times
                (onsets, whys, whos, a0_list), offset = found_at
                n = len(reactions)
                end = offset + n
                reaction_col += reactions
                onset_col += [None if math.isnan(o) else o for o in onsets[offset:end]]
                why_col += whys[offset:end]
                sources += whos[offset:end]
                a0s += a0_list[offset:end]
                probabilities += [1.0] * n
                models += ['fixed'] * n
            else:   # the bins of a distribution (M4) or of the looming model (M11)
                bins = self._bins(work, config, warning, reason, aeb)
                model = config.reaction_model
                n = bins.reactions.shape[0]
                reaction_col += bins.reactions.tolist()
                onset_col += [None if math.isnan(o) else float(o) for o in bins.onsets]
                why_col += bins.reasons
                sources += bins.sources
                a0s += bins.a0.tolist()
                probabilities += bins.probabilities.tolist()
                models += [model] * n
            fovs += [fov] * n
            triggers += [warning.trigger_ttc_s] * n
            decels += [decel] * n
            rows += [full_row] * n
            warned += [warning.warning_time_s] * n
            jerks += [jerk] * n
        spec_models = any(m != 'fixed' for m in models) or any(a0s)
        all_keys = tuple(upstream_keys) + keys
        self.publisher.publish(encode_brake_command_columns(
            case.case_id, fov_deg=fovs, trigger_ttc_s=triggers, reaction_s=reaction_col,
            brake_time=onset_col, deceleration=decels, reason=why_col, brake_source=sources,
            warning_time=warned,
            jerk=jerks if any(j is not None for j in jerks) else None,
            probability=probabilities if spec_models else None,
            reaction_model=models if spec_models else None,
            initial_deceleration=a0s if spec_models else None,
            grid_keys=all_keys, grid_values=rows if all_keys else None,
            stamp=self.stamp_pair(), frame_id=self.p['frame_id']))
        self.cases_done += 1

    def _config(self, point: dict[str, Any]) -> ModelConfig:
        """The driver and brake keys of one grid point (the node's values elsewhere)."""
        return model_config({name: point.get(name, self.p[name]) for name in DRIVER_KEYS})

    @staticmethod
    def _bins(work: CaseWork, config: ModelConfig, warning: Warning, reason: str,
              aeb: float | None) -> Bins:
        """The reaction bins of one warning entry: those of the distribution (SPEC-models
        M4) or of the looming model (M11, :func:`~fcw_ros.core.models.pipeline.reaction_bins`)
        with their onsets (:func:`~fcw_ros.core.models.pipeline.bin_onsets`); fixed reaction
        times are :func:`~fcw_ros.core.models.pipeline.fixed_onsets` in :meth:`_respond`."""
        decision = Decision(warning.warning_time_s, reason)
        onset = None if aeb is None else Decision(aeb, '')
        found = reaction_bins(work, config, decision)
        assert found is not None
        return bin_onsets(work, config, decision, onset, found[0], found[1], None)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the driver model node (``ros2 run fcw_ros driver_model [--ros-args ...]``)."""
    return run_node(DriverModelNode, argv, interface=INTERFACE)


if __name__ == '__main__':
    raise SystemExit(main())
