//! numpy <-> faer conversions.

use fullcar_core::faer::Mat;
use fullcar_core::num_complex::Complex64;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;

/// A 2-D float64 array as a faer matrix. Contiguous arrays (C or Fortran
/// order, the usual case) are read as one slice, without building a strided
/// view; other layouts go through the view.
pub fn mat(a: &PyReadonlyArray2<'_, f64>) -> Mat<f64> {
    let (rows, cols) = match *a.shape() {
        [r, c] => (r, c),
        _ => (0, 0), // (a 2-D array by its type)
    };
    if a.is_c_contiguous() {
        if let Ok(s) = a.as_slice() {
            // row-major: column j is every cols-th entry from j, written
            // down the (contiguous) faer column
            let mut m = Mat::<f64>::zeros(rows, cols);
            for j in 0..cols {
                let src = s.get(j..).unwrap_or(&[]).iter().step_by(cols);
                m.col_mut(j).iter_mut().zip(src).for_each(|(x, v)| *x = *v);
            }
            return m;
        }
    } else if a.is_fortran_contiguous() {
        if let Ok(s) = a.as_slice() {
            // column-major, as faer's columns
            let mut m = Mat::<f64>::zeros(rows, cols);
            for (j, src) in s.chunks_exact(rows.max(1)).take(cols).enumerate() {
                m.col_mut(j).iter_mut().zip(src).for_each(|(x, v)| *x = *v);
            }
            return m;
        }
    }
    let v = a.as_array();
    Mat::from_fn(rows, cols, |i, j| v[[i, j]])
}

/// An optional 2-D array.
pub fn opt_mat(a: &Option<PyReadonlyArray2<'_, f64>>) -> Option<Mat<f64>> {
    a.as_ref().map(mat)
}

/// A 1-D float64 array as a Vec.
pub fn vec1(a: &PyReadonlyArray1<'_, f64>) -> Vec<f64> {
    a.as_array().iter().copied().collect()
}

/// A faer matrix as a new 2-D numpy array, written in place into the
/// array numpy allocates (no intermediate buffer).
/// (C order; the column-major matrix is transposed in tiles that stay in
/// cache, which matters for long time series such as 49 x 10,001 outputs).
pub fn to_py<'py>(py: Python<'py>, m: &Mat<f64>) -> Bound<'py, PyArray2<f64>> {
    let (rows, cols) = (m.nrows(), m.ncols());
    let arr = PyArray2::<f64>::zeros(py, [rows, cols], false);
    // SAFETY: `arr` was created just above (C-contiguous, owned here); no
    // other reference to its data exists while it is filled
    match unsafe { arr.as_slice_mut() } {
        Ok(out) => write_rows(m, out),
        // (never: a new C-order array is contiguous) entry by entry
        Err(_) => return Array2::from_shape_fn((rows, cols), |(i, j)| m[(i, j)]).into_pyarray(py),
    }
    arr
}

/// `m` in row-major order into `out` (`rows * cols` entries).
fn write_rows(m: &Mat<f64>, out: &mut [f64]) {
    const TILE: usize = 32;
    let (rows, cols) = (m.nrows(), m.ncols());
    if rows * cols <= TILE * TILE {
        // small (in cache anyway): column by column, every cols-th entry from j
        for j in 0..cols {
            let dst = out.get_mut(j..).unwrap_or(&mut []).iter_mut().step_by(cols);
            dst.zip(m.col(j).iter()).for_each(|(o, x)| *o = *x);
        }
    } else {
        for j0 in (0..cols).step_by(TILE) {
            let j1 = (j0 + TILE).min(cols);
            for i0 in (0..rows).step_by(TILE) {
                let i1 = (i0 + TILE).min(rows);
                for j in j0..j1 {
                    let col = m.col(j).try_as_col_major().map(|c| c.as_slice());
                    for i in i0..i1 {
                        out[i * cols + j] = match col {
                            Some(c) => c[i],
                            None => m[(i, j)],
                        };
                    }
                }
            }
        }
    }
}

/// Complex values as a 1-D numpy array.
pub fn complex_to_py<'py>(py: Python<'py>, v: &[Complex64]) -> Bound<'py, PyArray1<Complex64>> {
    v.to_vec().into_pyarray(py)
}

/// A Vec as a 1-D numpy array.
pub fn vec_to_py<'py>(py: Python<'py>, v: Vec<f64>) -> Bound<'py, PyArray1<f64>> {
    v.into_pyarray(py)
}

/// A row-major `rows x cols` buffer as a 2-D numpy array (moved, not copied).
pub fn rows_to_py<'py>(py: Python<'py>, data: Vec<f64>, rows: usize, cols: usize) -> PyResult<Bound<'py, PyArray2<f64>>> {
    Array2::from_shape_vec((rows, cols), data)
        .map(|a| a.into_pyarray(py))
        .map_err(|e| crate::FullcarError::new_err(format!("internal error: a {rows}x{cols} result has the wrong size ({e})")))
}
