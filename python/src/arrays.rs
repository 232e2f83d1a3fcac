//! numpy in and out: arguments checked (real numbers, the robot's shape, finite) and read
//! without a copy where they are contiguous float64 already; results handed to numpy as the
//! vectors they were computed into.

use numpy::{PyArray1, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use std::borrow::Cow;

/// An argument as a float64 array: itself if it is one, otherwise numpy's `asarray` of it
/// converted, if it holds real numbers (integers or floats). Anything else is a `TypeError`
/// naming the argument.
pub fn float_array<'py>(
    value: &Bound<'py, PyAny>,
    name: &str,
) -> PyResult<PyReadonlyArrayDyn<'py, f64>> {
    let py = value.py();
    let array = match value.cast::<PyArrayDyn<f64>>() {
        Ok(array) => array.clone(),
        Err(_) => {
            let numpy = py.import("numpy")?;
            let array = numpy.call_method1("asarray", (value,)).map_err(|e| {
                PyValueError::new_err(format!("{name}: not an array of numbers: {e}"))
            })?;
            let dtype = array.getattr("dtype")?;
            let kind: String = dtype.getattr("kind")?.extract()?;
            if !matches!(kind.as_str(), "i" | "u" | "f") {
                return Err(PyTypeError::new_err(format!(
                    "{name}: expected real numbers (an array of floats or integers), got an \
                     array of dtype {}",
                    dtype.str()?
                )));
            }
            let converted = array.call_method1("astype", (numpy.getattr("float64")?,))?;
            converted
                .cast_into::<PyArrayDyn<f64>>()
                .map_err(PyErr::from)?
        }
    };
    array
        .try_readonly()
        .map_err(|e| PyValueError::new_err(format!("{name}: {e}")))
}

/// A shape as Python writes it: `(7,)`, `(100, 7)`.
pub fn shape_text(shape: &[usize]) -> String {
    match shape {
        [one] => format!("({one},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// A vector argument of `width` values, or a batch of them, one per row.
pub struct Rows<'py> {
    name: &'static str,
    array: PyReadonlyArrayDyn<'py, f64>,
    /// `None` for one vector (shape `(width,)`), else the rows of a `(k, width)` batch.
    pub batch: Option<usize>,
}

impl<'py> Rows<'py> {
    /// `value` as `(width,)` or `(k, width)`, finite; `what` says what the width counts
    /// ("one per joint").
    pub fn read(
        value: &Bound<'py, PyAny>,
        name: &'static str,
        width: usize,
        what: &str,
    ) -> PyResult<Self> {
        let rows = Rows::read_unchecked(value, name, width, what)?;
        rows.check_finite(width)?;
        Ok(rows)
    }

    /// [`Rows::read`] without the check that the values are finite (a log's reader makes it).
    pub fn read_unchecked(
        value: &Bound<'py, PyAny>,
        name: &'static str,
        width: usize,
        what: &str,
    ) -> PyResult<Self> {
        let array = float_array(value, name)?;
        let shape = array.shape().to_vec();
        let batch = match shape.as_slice() {
            [w] if *w == width => None,
            [k, w] if *w == width => Some(*k),
            _ => {
                return Err(PyValueError::new_err(format!(
                    "{name}: expected shape ({width},) or (k, {width}) ({width} values, {what}), got {}",
                    shape_text(&shape)
                )))
            }
        };
        Ok(Rows { name, array, batch })
    }

    /// The values row by row: the array's own memory where it is contiguous.
    pub fn values(&self) -> Cow<'_, [f64]> {
        // `as_slice` takes any contiguous array, Fortran order too: row by row only for C order.
        match self.array.is_c_contiguous() {
            true => match self.array.as_slice() {
                Ok(values) => Cow::Borrowed(values),
                Err(_) => Cow::Owned(self.array.as_array().iter().copied().collect()),
            },
            false => Cow::Owned(self.array.as_array().iter().copied().collect()),
        }
    }

    fn check_finite(&self, width: usize) -> PyResult<()> {
        let view = self.array.as_array();
        let Some(at) = view.iter().position(|v| !v.is_finite()) else {
            return Ok(());
        };
        let value = view.iter().nth(at).copied().unwrap_or(f64::NAN);
        let index = match self.batch {
            None => format!("{at}"),
            Some(_) => format!("{}, {}", at / width, at % width),
        };
        Err(PyValueError::new_err(format!(
            "{}[{index}] is {value}: the inputs must be finite",
            self.name
        )))
    }

    pub fn name(&self) -> &'static str {
        self.name
    }

    pub fn shape(&self) -> Vec<usize> {
        self.array.shape().to_vec()
    }
}

/// The arguments' common batch: all one vector each, or all batches of the same rows.
pub fn common_batch(arguments: &[Rows<'_>]) -> PyResult<Option<usize>> {
    let Some(first) = arguments.first() else {
        return Ok(None);
    };
    for other in &arguments[1..] {
        if other.batch != first.batch {
            return Err(PyValueError::new_err(format!(
                "{} has shape {} but {} has shape {}: give every input the same shape, (N,) \
                 for one state or (k, N) for k states",
                first.name(),
                shape_text(&first.shape()),
                other.name(),
                shape_text(&other.shape())
            )));
        }
    }
    Ok(first.batch)
}

/// `values` (row by row) as an array of shape `(rows,) + tail` for a batch, `tail` for one.
pub fn to_array<'py>(
    py: Python<'py>,
    values: Vec<f64>,
    batch: Option<usize>,
    tail: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    let shape: Vec<usize> = batch.into_iter().chain(tail.iter().copied()).collect();
    let flat = PyArray1::from_vec(py, values);
    // A reshape of a fresh contiguous array is a view, not a copy.
    flat.into_any()
        .call_method1("reshape", (PyTuple::new(py, shape)?,))
}
