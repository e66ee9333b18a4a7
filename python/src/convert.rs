//! numpy arrays to nalgebra matrices and back. Inputs are taken as array
//! likes (lists, tuples, integer arrays are converted), so `[[0, 1], [-2,
//! -3]]` works as `numpy.array([[0., 1.], [-2., -3.]])` does.

use numpy::ndarray::Array2;
use numpy::{AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArrayLike1, PyArrayLike2};
use pyo3::prelude::*;
use sampled_data::{Complex, DMatrix};

/// A 2-D array like as a matrix.
pub fn matrix(a: &PyArrayLike2<'_, f64, AllowTypeChange>) -> DMatrix<f64> {
    let v = a.as_array();
    DMatrix::from_fn(v.nrows(), v.ncols(), |i, j| v[[i, j]])
}

/// An optional 2-D array like.
pub fn matrix_or(a: Option<&PyArrayLike2<'_, f64, AllowTypeChange>>) -> Option<DMatrix<f64>> {
    a.map(matrix)
}

/// A 1-D array like as a vector.
pub fn vector(a: &PyArrayLike1<'_, f64, AllowTypeChange>) -> Vec<f64> {
    a.as_array().iter().copied().collect()
}

/// A matrix as a new 2-D float64 array.
pub fn array<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((m.nrows(), m.ncols()), |(i, j)| m[(i, j)]).into_pyarray(py)
}

/// Complex numbers as a new 1-D complex128 array.
pub fn complex_array<'py>(
    py: Python<'py>,
    v: &[Complex<f64>],
) -> Bound<'py, PyArray1<num_complex::Complex64>> {
    v.iter()
        .map(|z| num_complex::Complex64::new(z.re, z.im))
        .collect::<Vec<_>>()
        .into_pyarray(py)
}

/// Python complex numbers (or reals) as ours.
pub fn complexes(v: &[num_complex::Complex64]) -> Vec<Complex<f64>> {
    v.iter().map(|z| Complex::new(z.re, z.im)).collect()
}
