//! Python bindings of the task vocabulary: `osid.tasks.Task` holds an `osid_tasks::TaskSpec`.
//!
//! A task is built from keyword arguments through serde, exactly as a scenario file's
//! `[[tasks]]` table is: the same field names, defaults and error messages (an unknown field
//! raises naming it and listing the valid ones). The Python package defines one class per task
//! type (`osid.tasks.Se3`, `Com`, …, from `TASK_TYPES`), each `Class(name, **fields)`.
//!
//! Pushing a task on a `Controller` builds the Rust task and marks the handle as consumed:
//! pushing it again raises.
use crate::convert::{dict_to_map, err, from_value};
use osid_tasks::{TASK_TYPES, TaskSpec};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// A task description (`type` and fields); see the module docs.
#[pyclass(name = "Task", module = "osid.tasks", subclass)]
pub struct PyTask {
    pub(crate) spec: TaskSpec,
    pub(crate) pushed: bool,
}

/// The spec from a type name, a task name and fields (validated: numbers in range, masks).
fn spec_of(kind: &str, name: &str, fields: serde_json::Map<String, serde_json::Value>) -> PyResult<TaskSpec> {
    let mut m = fields;
    for reserved in ["type", "name"] {
        if m.contains_key(reserved) {
            return Err(err(format!("task '{name}': `{reserved}` is given as the argument, not as a field")));
        }
    }
    m.insert("type".into(), kind.into());
    m.insert("name".into(), name.into());
    let spec: TaskSpec = serde_json::from_value(serde_json::Value::Object(m)).map_err(|e| match TASK_TYPES.contains(&kind) {
        true => err(format!("task '{name}' ({kind}): {e}")),
        false => err(format!("unknown task type `{kind}` (expected one of: {})", TASK_TYPES.join(", "))),
    })?;
    spec.validate().map_err(err)?;
    Ok(spec)
}

/// `spec` with some fields replaced (validated).
pub(crate) fn with_fields(spec: &TaskSpec, fields: Option<&Bound<'_, PyDict>>) -> PyResult<TaskSpec> {
    let serde_json::Value::Object(mut m) = serde_json::to_value(spec).map_err(err)? else { unreachable!("a spec is a map") };
    let kind = spec.type_name();
    let name = spec.name().to_string();
    m.remove("type");
    m.remove("name");
    if let Some(f) = fields {
        m.extend(dict_to_map(f, &format!("task '{name}'"))?);
    }
    spec_of(kind, &name, m)
}

#[pymethods]
impl PyTask {
    /// `Task(type, name, **fields)`: a task of `type` (one of `TASK_TYPES`); `None` for a field
    /// means its default.
    #[new]
    #[pyo3(signature = (r#type, name, **fields))]
    fn new(r#type: &str, name: &str, fields: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let m = match fields {
            Some(f) => dict_to_map(f, &format!("task '{name}'"))?,
            None => serde_json::Map::new(),
        };
        Ok(PyTask { spec: spec_of(r#type, name, m)?, pushed: false })
    }
    /// A task from a TOML table (the form of a scenario file's `[[tasks]]` entry, without `level`).
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        let spec: TaskSpec = toml::from_str(text).map_err(|e| err(e.message().trim()))?;
        spec.validate().map_err(err)?;
        Ok(PyTask { spec, pushed: false })
    }
    /// The task as a TOML table.
    fn to_toml(&self) -> PyResult<String> {
        toml::to_string(&self.spec).map_err(err)
    }
    /// The task's fields (with their defaults), as a dict.
    fn fields<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let mut v = serde_json::to_value(&self.spec).map_err(err)?;
        if let Some(m) = v.as_object_mut() {
            m.remove("type");
            m.remove("name");
        }
        from_value(py, &v)
    }
    /// A new (unpushed) task with some fields replaced.
    #[pyo3(signature = (**fields))]
    fn with_fields(&self, fields: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        Ok(PyTask { spec: with_fields(&self.spec, fields)?, pushed: false })
    }
    /// The task's name (unique within a controller).
    #[getter]
    fn name(&self) -> &str {
        self.spec.name()
    }
    /// The task's type (`"se3"`, `"com"`, …).
    #[getter]
    fn r#type(&self) -> &'static str {
        self.spec.type_name()
    }
    /// Whether the handle was already pushed on a controller (it then cannot be pushed again).
    #[getter]
    fn pushed(&self) -> bool {
        self.pushed
    }
    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.cast::<PyTask>().is_ok_and(|o| o.borrow().spec == self.spec)
    }
    fn __repr__(&self) -> String {
        let fields = toml::to_string(&self.spec).unwrap_or_default().lines().filter(|l| !l.starts_with("type =") && !l.starts_with("name =")).collect::<Vec<_>>().join(", ");
        format!("osid.tasks.Task({:?}, {:?}{}{})", self.spec.type_name(), self.spec.name(), if fields.is_empty() { "" } else { ", " }, fields)
    }
}

/// Registers the `tasks` submodule: `Task` and `TASK_TYPES`.
pub fn register(parent: &Bound<'_, PyModule>) -> PyResult<()> {
    let m = PyModule::new(parent.py(), "tasks")?;
    m.add_class::<PyTask>()?;
    m.add("TASK_TYPES", TASK_TYPES.to_vec())?;
    parent.add_submodule(&m)?;
    Ok(())
}
