"""A compiled argsort (heap sort) for the kernels: numba's ``np.argsort`` alone costs
seconds of first compilation (measured in ``benchmarks/coldstart.py``), this a
fraction of one."""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def argsort(key):
    """Indices that sort ``key (n,)`` ascending (not stable)."""
    n = key.shape[0]
    idx = np.arange(n)
    # heapify (max-heap on key), then move the largest to the end, repeatedly
    for start in range(n // 2 - 1, -1, -1):
        _sift(key, idx, start, n)
    root = np.int64(0)  # typed: a literal 0 would compile _sift a second time
    for end in range(n - 1, 0, -1):
        idx[0], idx[end] = idx[end], idx[0]
        _sift(key, idx, root, end)
    return idx


@njit(cache=True)
def _sift(key, idx, i, n):
    while True:
        c = 2 * i + 1
        if c >= n:
            return
        if c + 1 < n and key[idx[c + 1]] > key[idx[c]]:
            c += 1
        if key[idx[c]] <= key[idx[i]]:
            return
        idx[i], idx[c] = idx[c], idx[i]
        i = c
