# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""The SPEC-models keys as node parameters and the ``grid`` parameter (the ``--grid`` axes)."""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
import functools
from typing import Any, TYPE_CHECKING

from fcw_ros.core.errors import ParameterError
from fcw_ros.nodes.parameters import Param

if TYPE_CHECKING:
    from fcw_ros.core.models import ModelConfig

__all__ = ['Axes', 'GRID_PARAM', 'axis_points', 'model_config', 'model_key_params',
           'parse_grid']


@functools.lru_cache(maxsize=1024)
def _paper_with(items: tuple[tuple[str, type, Any], ...]) -> ModelConfig:
    from fcw_ros.core.models import PAPER  # noqa: PLC0415

    return PAPER.replace({name: value for name, _, value in items})


def model_config(values: Mapping[str, Any]) -> ModelConfig:
    """``PAPER.replace(values)``, built once per distinct ``values`` (a ModelConfig is
    immutable): the nodes ask for the same setting for every case.

    The values' types are part of the key (``1`` and ``True`` are kept apart); a value
    that cannot be hashed is not kept.

    :raises ParameterError: unknown key or bad value (never kept)
    """
    try:
        return _paper_with(tuple((name, type(value), value) for name, value in values.items()))
    except TypeError:   # an unhashable value (a list)
        from fcw_ros.core.models import PAPER  # noqa: PLC0415

        return PAPER.replace(values)


#: Descriptor ranges of the double keys (the default range: 0 to 1000).
_KEY_RANGES = {'sensor.mount_x': (-20.0, 20.0), 'sensor.mount_y': (-20.0, 20.0),
               'brake.decel_mps2': (0.0, 50.0)}


def _model_key_check(name: str) -> Callable[[Any], Any]:
    from fcw_ros.core.models import check_value  # noqa: PLC0415

    def check(value: Any) -> Any:
        return check_value(name, value)
    return check


def model_key_params(*names: str) -> tuple[Param, ...]:
    """SPEC-models K keys as node parameters under their K names (``sensor.latency_s``...).

    Each is validated by the core's :func:`fcw_ros.core.models.check_value` (the message
    names the key, the value and what is allowed) and described by the key's help and
    allowed values.

    :param names: K key names
    """
    from fcw_ros.core.models import KEYS  # noqa: PLC0415

    by_name = {key.name: key for key in KEYS}
    out = []
    for name in names:
        key = by_name[name]
        default = key.default
        description = f'SPEC-models key {name}: {key.help}.'
        float_range = None
        if isinstance(default, float) and not isinstance(default, bool):
            float_range = _KEY_RANGES.get(name, (0.0, 1000.0))
        out.append(Param(name, default, description, check=_model_key_check(name),
                         float_range=float_range,
                         int_range=(1, 10_000) if isinstance(default, int) and not
                         isinstance(default, bool) else None,
                         constraints=key.allowed_text()))
    return tuple(out)


Axes = tuple[tuple[str, tuple[Any, ...]], ...]


def parse_grid(value: str) -> Axes:
    """The ``grid`` parameter: SPEC-models ``--grid`` axes as ``KEY=V1,V2;KEY2=W1,W2``.

    Each key and value as ``--grid`` takes them (:func:`fcw_ros.core.models.parse_values`);
    a value the node graph does not run is refused as a single value would be.

    :raises ParameterError: naming the key
    """
    from fcw_ros.core.models import parse_assignment, parse_values  # noqa: PLC0415

    axes: list[tuple[str, tuple[Any, ...]]] = []
    for part in (piece.strip() for piece in str(value).split(';')):
        if not part:
            continue
        name, raw = parse_assignment(part)
        if name in dict(axes):
            raise ParameterError('grid', f'{name} given twice')
        values = parse_values(name, raw)
        check = _model_key_check(name)
        axes.append((name, tuple(check(v) for v in values)))
    return tuple(axes)


GRID_PARAM = Param(
    'grid', '', "SPEC-models grid axes, as --grid: 'KEY=V1,V2;KEY2=W1,W2' ('' for none). "
    'Give every node of the graph the same text: each expands the axes of its own keys, '
    'first axis outermost, and the evaluator orders rows and columns as the core does.',
    check=parse_grid, constraints='KEY=V1,V2,... separated by ;')


def axis_points(axes: Axes, keys: Sequence[str]) -> tuple[tuple[str, ...],
                                                          list[tuple[tuple[str, ...],
                                                                     dict[str, Any]]]]:
    """The axes of ``keys`` among ``axes`` and their points, in product order.

    :returns: ``(axis keys, [(value texts, {key: value}), ...])``; one empty point without
        axes
    """
    import itertools  # noqa: PLC0415

    from fcw_ros.core.models import value_text  # noqa: PLC0415

    mine = [(name, values) for name, values in axes if name in keys]
    names = tuple(name for name, _ in mine)
    points = [(tuple(value_text(v) for v in combo), dict(zip(names, combo, strict=True)))
              for combo in itertools.product(*(values for _, values in mine))]
    return names, points
