"""The row gather and scatter kernels against NumPy's fancy indexing."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from evorobo.genomes.rows import put_rows, take_rows

NO_MARKS = np.zeros((0, 1), np.uint8)


def _population(seed: int, n: int, width: int):
    rng = np.random.default_rng(seed)
    length = rng.integers(1, width + 1, n).astype(np.int32)
    code = np.zeros((n, width), np.int16)
    marks = np.zeros((n, width), np.uint8)
    for i, m in enumerate(length):
        code[i, :m] = rng.integers(0, 6, m)
        marks[i, :m] = rng.integers(0, 2, m)
    return code, length, marks


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**31), st.integers(1, 12), st.integers(1, 9), st.integers(0, 15))
def test_take_rows_is_numpy_take(seed, n, width, k):
    code, length, marks = _population(seed, n, width)
    idx = np.random.default_rng(seed + 1).integers(0, n, k)
    w = max(int(length[idx].max()), 1) if k else 1
    out, lens, kept = take_rows(code, length, marks, idx)
    np.testing.assert_array_equal(out, code[idx, :w])
    np.testing.assert_array_equal(lens, length[idx])
    np.testing.assert_array_equal(kept, marks[idx, :w])
    assert out.dtype == code.dtype and lens.dtype == length.dtype
    out, _, kept = take_rows(code, length, NO_MARKS, idx)
    np.testing.assert_array_equal(out, code[idx, :w])
    assert kept.shape[0] == 0


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**31), st.integers(1, 12), st.integers(1, 9), st.integers(1, 12))
def test_put_rows_is_numpy_assignment(seed, n, width, src_width):
    rng = np.random.default_rng(seed)
    dst = rng.integers(0, 2, (n, width)).astype(np.uint8)
    rows = rng.permutation(n)[: rng.integers(0, n + 1)]
    src = rng.integers(0, 2, (len(rows), src_width)).astype(np.uint8)
    want = dst.copy()
    want[rows] = 0
    want[rows, :min(width, src_width)] = src[:, :width]
    put_rows(dst, rows.astype(np.int64), src)
    np.testing.assert_array_equal(dst, want)


def test_out_of_range_rows_raise():
    code, length, marks = _population(0, 4, 5)
    with pytest.raises(IndexError):
        take_rows(code, length, marks, np.array([0, 4]))
    with pytest.raises(IndexError):
        take_rows(code, length, marks, np.array([-1]))
    with pytest.raises(IndexError):
        put_rows(marks, np.array([7]), marks[:1])
