# Copyright 2026 The fcw_ros Authors
# SPDX-License-Identifier: Apache-2.0
"""Exact sums of float64 values into numbered cells, part by part.

The rates of summary.csv are exact-rounded sums (:func:`math.fsum`): they do not depend on
the order of the terms. :class:`ExactSums` gives the same sums without holding the terms:
each value ``x = M * 2**(E - 53)`` (:func:`numpy.frexp`, ``|M| < 2**53`` an integer) is
split into two integer halves of ``M`` (``M = H * 2**26 + L``, ``0 <= L < 2**26``), and the
halves are added as int64 per exponent, quantity and cell (exact for up to 2**36 values
per cell: no overflow for any run that fits on a disk). The sum of a set of cells is the
exact integer of those halves, rounded once to the nearest float (round half to even, by
Python's correctly rounded integer division): what :func:`math.fsum` gives of the same
values in any order. So a run's summary can be gathered chunk by chunk while the chunks
are written, instead of reading every row back.

Non-finite values are refused (:func:`math.fsum` would give inf or nan; no outcome holds
one).
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np
from numpy.typing import NDArray

__all__ = ['ExactSums']

_HALF = 26
_MASK = (1 << _HALF) - 1
_MANTISSA = 53


class ExactSums:
    """Exact running sums of ``quantities`` float64 quantities into cells 0, 1, ...

    :param quantities: how many quantities each row carries
    """

    def __init__(self, quantities: int):
        self.quantities = int(quantities)
        self._capacity = 0
        self._by_exponent: dict[int, NDArray[np.int64]] = {}   # E -> (2, quantities, cells)
        self._exact: tuple[list[list[int]], int] | None = None

    def add(self, cells: NDArray[np.integer[Any]], values: NDArray[np.float64]) -> None:
        """Add one row per cell index: ``values[q, i]`` of quantity ``q`` into cell
        ``cells[i]`` (any cell index >= 0; the cells grow as needed).

        :param cells: shape (rows,)
        :param values: shape (quantities, rows), finite
        :raises ValueError: a value is not finite, or the shapes do not match
        """
        values = np.asarray(values, dtype=np.float64)
        cells = np.asarray(cells, dtype=np.int64)
        if values.shape != (self.quantities, cells.shape[0]):
            raise ValueError(f'values of shape {values.shape} for {self.quantities} '
                             f'quantities of {cells.shape[0]} rows')
        if not cells.size:
            return
        if not np.isfinite(values).all():
            raise ValueError('a value to sum is not finite')
        if int(cells.min()) < 0:
            raise ValueError('a cell index is negative')
        self._grow(int(cells.max()) + 1)
        self._exact = None
        mantissa, exponent = np.frexp(values)
        whole = (mantissa * float(1 << _MANTISSA)).astype(np.int64)   # exact: 53 bits
        used = whole != 0
        if not used.any():
            return
        exponents = exponent[used]
        low_e, high_e = int(exponents.min()), int(exponents.max())
        if high_e - low_e < 128:   # the usual case: one bin per exponent in the range
            present, offset = np.arange(low_e, high_e + 1), exponents - low_e
        else:                      # a wide range: bins for the exponents present only
            present, offset = np.unique(exponents, return_inverse=True)
        span = self.quantities * self._capacity
        # one bin per (exponent, quantity, cell); float64 bin sums of the halves are exact
        # while below 2**53: fewer than 2**26 rows per call (checked)
        if cells.shape[0] >= 1 << _HALF:
            raise ValueError(f'at most {(1 << _HALF) - 1} rows per call')
        key = (offset.astype(np.int64).reshape(-1) * span
               + (np.arange(self.quantities, dtype=np.int64)[:, None] * self._capacity
                  + cells[None, :])[used])
        length = len(present) * span
        chosen = whole[used]
        high = np.bincount(key, weights=(chosen >> _HALF).astype(np.float64), minlength=length)
        low = np.bincount(key, weights=(chosen & _MASK).astype(np.float64), minlength=length)
        high = high.astype(np.int64).reshape(-1, span)
        low = low.astype(np.int64).reshape(-1, span)
        for row in np.flatnonzero(high.any(axis=1) | low.any(axis=1)).tolist():
            e = int(present[row])
            sums = self._by_exponent.get(e)
            if sums is None:
                sums = np.zeros((2, span), dtype=np.int64)
                self._by_exponent[e] = sums
            sums[0] += high[row]
            sums[1] += low[row]

    def _grow(self, cells: int) -> None:
        if cells <= self._capacity:
            return
        capacity = max(cells, 2 * self._capacity, 64)
        for e, sums in self._by_exponent.items():
            grown = np.zeros((2, self.quantities, capacity), dtype=np.int64)
            grown[:, :, :self._capacity] = sums.reshape(2, self.quantities, self._capacity)
            self._by_exponent[e] = grown.reshape(2, -1)
        self._capacity = capacity

    def _integers(self) -> tuple[list[list[int]], int]:
        """Per quantity and cell, the exact sum as an integer times ``2**-scale``; and
        ``scale``.

        The exponents are combined in int64 a window at a time (as many consecutive
        exponents as the bit length of the largest half-sum leaves room for), then once
        per window in Python integers.
        """
        if self._exact is None:
            span = self.quantities * self._capacity
            total: list[int] = [0] * span
            exponents = sorted(self._by_exponent)
            lowest = exponents[0] if exponents else 0
            if exponents:
                largest = max(int(np.abs(sums).max()) for sums in self._by_exponent.values())
                width = max(1, 56 - largest.bit_length())   # 62 bits for sum and shifts
                window_of: dict[int, list[int]] = {}
                for e in exponents:
                    window_of.setdefault((e - lowest) // width, []).append(e)
                for window, members in window_of.items():
                    base = lowest + window * width
                    high = np.zeros(span, dtype=np.int64)
                    low = np.zeros(span, dtype=np.int64)
                    for e in members:
                        high += self._by_exponent[e][0] << (e - base)
                        low += self._by_exponent[e][1] << (e - base)
                    shift = base - lowest
                    for index, (upper, lower) in enumerate(zip(high.tolist(), low.tolist(),
                                                               strict=True)):
                        if upper or lower:
                            total[index] += ((upper << _HALF) + lower) << shift
            self._exact = ([total[q * self._capacity:(q + 1) * self._capacity]
                            for q in range(self.quantities)], _MANTISSA - lowest)
        return self._exact

    def total(self, quantity: int, cells: Iterable[int]) -> float:
        """The exact-rounded sum of ``quantity`` over ``cells`` (0.0 for none)."""
        exact, scale = self._integers()
        value = sum((exact[quantity][c] for c in cells if c < self._capacity), 0)
        return value / (1 << scale) if scale >= 0 else float(value << -scale)
