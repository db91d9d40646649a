//! faer views over flat f32 buffers and the single-threaded GEMM every layer calls.
//!
//! Layout conventions of the learner:
//! - activations and their gradients: column-major `[features x batch]`, contiguous, i.e.
//!   PyTorch's row-major `[batch, features]` (a sample's features are adjacent);
//! - weights: PyTorch's row-major `[out, in]`, viewed as a faer `[out x in]` matrix with row
//!   stride `in`.
//!
//! Parallelism is explicit and coarse: the batch is split into shards processed by rayon
//! workers (see `shards`), and inside a shard every GEMM runs sequentially on cache-sized tiles
//! (`Par::Seq`), so no GEMM pays thread synchronization and the elementwise epilogues run on
//! data that is still in L1/L2.

use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};

/// A contiguous column-major `[rows x cols]` view of the first `rows * cols` values.
#[inline]
#[track_caller]
pub fn cm(buf: &[f32], rows: usize, cols: usize) -> MatRef<'_, f32> {
    MatRef::from_column_major_slice(&buf[..rows * cols], rows, cols)
}

/// A mutable contiguous column-major `[rows x cols]` view of the first `rows * cols` values.
#[inline]
#[track_caller]
pub fn cm_mut(buf: &mut [f32], rows: usize, cols: usize) -> MatMut<'_, f32> {
    MatMut::from_column_major_slice_mut(&mut buf[..rows * cols], rows, cols)
}

/// A column-major `[rows x cols]` view whose columns start `ld` values apart (a block of rows of
/// a taller matrix, starting at `buf[0]`).
#[inline]
#[track_caller]
pub fn cm_strided(buf: &[f32], rows: usize, cols: usize, ld: usize) -> MatRef<'_, f32> {
    if cols == 0 {
        return MatRef::from_column_major_slice(&buf[..0], rows, 0);
    }
    MatRef::from_column_major_slice_with_stride(&buf[..(cols - 1) * ld + rows], rows, cols, ld)
}

/// Mutable version of [`cm_strided`].
#[inline]
#[track_caller]
pub fn cm_strided_mut(buf: &mut [f32], rows: usize, cols: usize, ld: usize) -> MatMut<'_, f32> {
    if cols == 0 {
        return MatMut::from_column_major_slice_mut(&mut buf[..0], rows, 0);
    }
    MatMut::from_column_major_slice_with_stride_mut(
        &mut buf[..(cols - 1) * ld + rows],
        rows,
        cols,
        ld,
    )
}

/// A row-major `[rows x cols]` tensor (a PyTorch weight) as a faer matrix.
#[inline]
#[track_caller]
pub fn rm(buf: &[f32], rows: usize, cols: usize) -> MatRef<'_, f32> {
    MatRef::from_row_major_slice(buf, rows, cols)
}

/// A mutable row-major `[rows x cols]` tensor.
#[inline]
#[track_caller]
pub fn rm_mut(buf: &mut [f32], rows: usize, cols: usize) -> MatMut<'_, f32> {
    MatMut::from_row_major_slice_mut(buf, rows, cols)
}

/// `dst = lhs * rhs` (`accumulate == false`) or `dst += lhs * rhs`, single-threaded.
#[inline]
#[track_caller]
pub fn gemm(dst: MatMut<'_, f32>, accumulate: bool, lhs: MatRef<'_, f32>, rhs: MatRef<'_, f32>) {
    gemm_par(dst, accumulate, lhs, rhs, Par::Seq)
}

/// [`gemm`] with an explicit parallelism (used where one large product is not sharded).
#[inline]
#[track_caller]
pub fn gemm_par(
    dst: MatMut<'_, f32>,
    accumulate: bool,
    lhs: MatRef<'_, f32>,
    rhs: MatRef<'_, f32>,
    par: Par,
) {
    assert!(
        dst.nrows() == lhs.nrows() && dst.ncols() == rhs.ncols() && lhs.ncols() == rhs.nrows(),
        "gemm: [{} x {}] = [{} x {}] * [{} x {}]",
        dst.nrows(),
        dst.ncols(),
        lhs.nrows(),
        lhs.ncols(),
        rhs.nrows(),
        rhs.ncols()
    );
    let beta = if accumulate {
        Accum::Add
    } else {
        Accum::Replace
    };
    matmul(dst, beta, lhs, rhs, 1.0f32, par);
}
