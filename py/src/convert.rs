//! The conversions between Python and Rust values, in one place: the `OsidError` exception,
//! numpy arrays ↔ slices and matrices, and Python values ↔ serde data (the task specs are built
//! from keyword arguments through serde, so that they accept exactly what a scenario file does).
use nalgebra::{DMatrix, Vector3};
use numpy::{AllowTypeChange, PyArray2, PyArrayLikeDyn, PyArrayMethods, PyReadonlyArray1, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

// Named as Python sees it (`osid.OsidError`), so that it pickles across processes (sweeps).
pyo3::create_exception!(osid, OsidError, pyo3::exceptions::PyValueError, "Error raised by osid (bad model file, bad input, unknown name, …).");

pub(crate) fn err<E: std::fmt::Display>(e: E) -> PyErr {
    OsidError::new_err(e.to_string())
}

/// A contiguous f64 view of a 1-D array, copying only if the array is not contiguous.
pub(crate) fn vec1<'a>(a: &'a PyReadonlyArray1<'_, f64>) -> std::borrow::Cow<'a, [f64]> {
    match a.as_slice() {
        Ok(s) => std::borrow::Cow::Borrowed(s),
        Err(_) => std::borrow::Cow::Owned(a.as_array().iter().copied().collect()),
    }
}

/// A 1-D array of length `n` with finite entries (`what` names it in the error).
pub(crate) fn finite_vec1(a: &PyReadonlyArray1<'_, f64>, what: &str, n: usize) -> PyResult<Vec<f64>> {
    let v = vec1(a).into_owned();
    if v.len() != n {
        return Err(err(format!("{what} has length {}, expected {n}", v.len())));
    }
    if v.iter().any(|x| !x.is_finite()) {
        return Err(err(format!("non-finite value in {what}")));
    }
    Ok(v)
}

pub(crate) fn mat_to_py<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Bound<'py, PyArray2<f64>> {
    let out = PyArray2::<f64>::zeros(py, [m.nrows(), m.ncols()], true);
    // SAFETY: `out` was just created here (Fortran order, contiguous) and no other reference to
    // it exists yet, so writing through a raw slice cannot alias.
    unsafe { out.as_slice_mut() }.expect("fresh Fortran array is contiguous").copy_from_slice(m.as_slice());
    out
}

/// Any array-like → (shape, row-major data) as float64.
fn array_any(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<(Vec<usize>, Vec<f64>)> {
    let a: PyArrayLikeDyn<'_, f64, AllowTypeChange> = obj.extract().map_err(|e| err(format!("{what}: expected a float64 array ({e})")))?;
    Ok((a.shape().to_vec(), a.as_array().iter().copied().collect()))
}

/// A 1-D float vector, of length `len` when given; non-finite entries are rejected when `finite`.
pub(crate) fn vector(obj: &Bound<'_, PyAny>, what: &str, len: Option<usize>, finite: bool) -> PyResult<Vec<f64>> {
    let (shape, data) = array_any(obj, what)?;
    if shape.len() != 1 {
        return Err(err(format!("{what}: expected a 1-D array, got shape {shape:?}")));
    }
    if let Some(n) = len
        && data.len() != n
    {
        return Err(err(format!("{what} has length {}, expected {n}", data.len())));
    }
    if finite && data.iter().any(|x| !x.is_finite()) {
        return Err(err(format!("non-finite value in {what}")));
    }
    Ok(data)
}

pub(crate) fn vec3(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<Vector3<f64>> {
    let v = vector(obj, what, Some(3), true)?;
    Ok(Vector3::new(v[0], v[1], v[2]))
}

/// An `(n, cols)` finite float matrix, as rows.
pub(crate) fn rows(obj: &Bound<'_, PyAny>, what: &str, cols: usize) -> PyResult<Vec<Vec<f64>>> {
    let (shape, data) = array_any(obj, what)?;
    if shape.len() != 2 || shape[1] != cols {
        return Err(err(format!("{what}: expected an array of shape (n, {cols}), got shape {shape:?}")));
    }
    if data.iter().any(|x| !x.is_finite()) {
        return Err(err(format!("non-finite value in {what}")));
    }
    Ok(data.chunks(cols).map(|c| c.to_vec()).collect())
}

/// A Python value as serde data: None, bool, int, float (finite), str, lists and tuples, dicts
/// with string keys, and anything with `tolist()` (numpy arrays and scalars). `what` names the
/// value in errors.
pub(crate) fn to_value(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<serde_json::Value> {
    use serde_json::Value;
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if obj.is_instance_of::<PyBool>() {
        return Ok(Value::Bool(obj.extract()?));
    }
    if obj.is_instance_of::<PyInt>() {
        return Ok(Value::from(obj.extract::<i64>().map_err(|e| err(format!("{what}: {e}")))?));
    }
    if obj.is_instance_of::<PyFloat>() {
        let x: f64 = obj.extract()?;
        return serde_json::Number::from_f64(x).map(Value::Number).ok_or_else(|| err(format!("non-finite value in {what}")));
    }
    if obj.is_instance_of::<PyString>() {
        return Ok(Value::String(obj.extract()?));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        return obj.try_iter()?.map(|x| to_value(&x?, what)).collect::<PyResult<Vec<_>>>().map(Value::Array);
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        return dict_to_map(d, what).map(Value::Object);
    }
    if obj.hasattr("tolist")? {
        return to_value(&obj.call_method0("tolist")?, what);
    }
    Err(err(format!("{what}: cannot use a value of type {}", obj.get_type().name()?)))
}

/// A dict with string keys as a serde map; entries whose value is None are left out (None means
/// "the default").
pub(crate) fn dict_to_map(d: &Bound<'_, PyDict>, what: &str) -> PyResult<serde_json::Map<String, serde_json::Value>> {
    let mut m = serde_json::Map::new();
    for (k, v) in d.iter() {
        let k: String = k.extract().map_err(|_| err(format!("{what}: keys must be strings")))?;
        if !v.is_none() {
            let value = to_value(&v, &format!("{what} `{k}`"))?;
            m.insert(k, value);
        }
    }
    Ok(m)
}

/// Serde data as a Python value (numbers as float or int, arrays as lists, maps as dicts).
pub(crate) fn from_value<'py>(py: Python<'py>, v: &serde_json::Value) -> PyResult<Bound<'py, PyAny>> {
    use serde_json::Value;
    Ok(match v {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => match n.as_i64() {
            Some(i) if !n.is_f64() => i.into_pyobject(py)?.into_any(),
            _ => n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any(),
        },
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Array(a) => PyList::new(py, a.iter().map(|x| from_value(py, x)).collect::<PyResult<Vec<_>>>()?)?.into_any(),
        Value::Object(m) => {
            let d = PyDict::new(py);
            for (k, x) in m {
                d.set_item(k, from_value(py, x)?)?;
            }
            d.into_any()
        }
    })
}
