//! numpy <-> faer conversions.

use fullcar_core::faer::Mat;
use fullcar_core::num_complex::Complex64;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;

/// A 2-D float64 array as a faer matrix.
pub fn mat(a: &PyReadonlyArray2<'_, f64>) -> Mat<f64> {
    let v = a.as_array();
    let s = a.shape();
    Mat::from_fn(s[0], s[1], |i, j| v[[i, j]])
}

/// An optional 2-D array.
pub fn opt_mat(a: &Option<PyReadonlyArray2<'_, f64>>) -> Option<Mat<f64>> {
    a.as_ref().map(mat)
}

/// A 1-D float64 array as a Vec.
pub fn vec1(a: &PyReadonlyArray1<'_, f64>) -> Vec<f64> {
    a.as_array().iter().copied().collect()
}

/// A faer matrix as a new 2-D numpy array.
pub fn to_py<'py>(py: Python<'py>, m: &Mat<f64>) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]).into_pyarray(py)
}

/// Complex values as a 1-D numpy array.
pub fn complex_to_py<'py>(py: Python<'py>, v: &[Complex64]) -> Bound<'py, PyArray1<Complex64>> {
    v.to_vec().into_pyarray(py)
}

/// A Vec as a 1-D numpy array.
pub fn vec_to_py<'py>(py: Python<'py>, v: Vec<f64>) -> Bound<'py, PyArray1<f64>> {
    v.into_pyarray(py)
}
