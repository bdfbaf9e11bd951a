//! `proxemic.World`: a validated world file, edited by the same dotted paths as
//! `proxemic sweep --set`, and `proxemic.WorldError`, whose message is the command line's
//! file:line:column report.

use crate::shipped::{SHIPPED, WALKS};
use proxemic_core::experiment::with_controller;
use proxemic_core::world::trajectory::{EmbeddedFiles, FileSource};
use proxemic_core::world::{self, ControllerKind, World};
use proxemic_core::world::{set_path, unset_path};
use pyo3::exceptions::{PyKeyError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyFloat, PyInt, PyList, PyString, PyTuple};

pyo3::create_exception!(
    _proxemic,
    WorldError,
    pyo3::exceptions::PyException,
    "A world file that cannot be read or is not a valid world; the message is the same \
     file:line:column report as `proxemic check` prints."
);

/// A world error raised as `proxemic.WorldError` with the command line's report.
pub fn world_error(err: world::WorldError) -> PyErr {
    WorldError::new_err(world::render_report(&err))
}

/// A validated world (`proxemic.World`).
#[pyclass(name = "World", module = "proxemic")]
#[derive(Clone)]
pub struct PyWorld {
    /// The validated world.
    pub world: World,
    /// The text it was validated from (edits rewrite it), for further edits.
    text: String,
    /// The files a shipped world's replays read, carried in the package (none for a world
    /// from a file or a string, whose replays read the disk).
    embedded: Option<EmbeddedFiles>,
}

impl PyWorld {
    /// The text the world was validated from (with every edit made so far).
    pub fn text(&self) -> &str {
        &self.text
    }

    fn parse(file: &str, text: String, embedded: Option<EmbeddedFiles>) -> PyResult<PyWorld> {
        let files = FileSource::beside(std::path::Path::new(file), embedded);
        let world = World::from_source_with(file, &text, &files).map_err(world_error)?;
        Ok(PyWorld {
            world,
            text,
            embedded,
        })
    }
}

/// A Python value as a TOML value: bool, int, float, str, or a list of those.
fn toml_value(value: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    // bool before int: Python's True is an int.
    if value.is_instance_of::<PyBool>() {
        Ok(toml::Value::Boolean(value.extract()?))
    } else if value.is_instance_of::<PyInt>() {
        Ok(toml::Value::Integer(value.extract()?))
    } else if value.is_instance_of::<PyFloat>() {
        Ok(toml::Value::Float(value.extract()?))
    } else if value.is_instance_of::<PyString>() {
        Ok(toml::Value::String(value.extract()?))
    } else if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let items: Vec<Bound<'_, PyAny>> = value.try_iter()?.collect::<PyResult<_>>()?;
        Ok(toml::Value::Array(
            items.iter().map(toml_value).collect::<PyResult<_>>()?,
        ))
    } else {
        Err(PyTypeError::new_err(format!(
            "a world value must be a bool, int, float, str or list, not {}",
            value.get_type().name()?
        )))
    }
}

impl PyWorld {
    /// Sets (`Some`) or removes (`None`) the value at a dotted path and validates the result;
    /// the world stays as it was when the edit makes it invalid.
    fn edit(&mut self, path: &str, value: Option<toml::Value>) -> PyResult<()> {
        let path = if path == "seed" { "run.seed" } else { path };
        let mut doc: toml::Table = toml::from_str(&self.text)
            .map_err(|e| PyValueError::new_err(format!("{}: {e}", self.world.file.display())))?;
        match value {
            None => unset_path(&mut doc, path),
            Some(value) => set_path(&mut doc, path, value),
        }
        .map_err(|e| PyKeyError::new_err(e.to_string()))?;
        let text = toml::to_string(&doc).map_err(|e| PyValueError::new_err(e.to_string()))?;
        let file = format!("{} [set {path}]", self.world.file.display());
        let mut edited = PyWorld::parse(&file, text, self.embedded)?;
        // Keep the file's own name (not the edit's label) for summaries.
        edited
            .world
            .spec
            .name
            .get_or_insert_with(|| self.world.name());
        edited.world.file = self.world.file.clone();
        *self = edited;
        Ok(())
    }
}

#[pymethods]
impl PyWorld {
    /// Parses and validates world text; `name` stands for the file in error reports.
    #[staticmethod]
    #[pyo3(signature = (text, name = "<string>"))]
    fn from_toml(text: String, name: &str) -> PyResult<PyWorld> {
        PyWorld::parse(name, text, None)
    }

    /// Sets the value at a dotted path (`"controller.impedance.stiffness_npm"`,
    /// `"robots[0].controller.kind"`, `"seed"` for `run.seed`), as `proxemic sweep --set`
    /// does, and validates the result; a world that the edit makes invalid raises
    /// `WorldError` and stays as it was.
    ///
    /// `None` removes the value or table at the path, so that its default applies again.
    /// Setting a controller's `kind` drops the tables of the other kinds, as `proxemic sweep`
    /// does.
    fn set(&mut self, path: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let value = if value.is_none() {
            None
        } else {
            Some(toml_value(value)?)
        };
        self.edit(path, value)
    }

    /// A copy of this world with a robot's controller switched to `kind` (`"external"` hands
    /// it to a Python controller), keeping that kind's table if the world has one. `robot` is
    /// a robot id (`"robot"` for `[robot]`, the default, or a `[[robots]]` id).
    #[pyo3(signature = (kind, robot = None))]
    fn with_controller(&self, kind: &str, robot: Option<&str>) -> PyResult<PyWorld> {
        let parsed: ControllerKind = toml::Value::String(kind.to_string())
            .try_into()
            .map_err(|e| PyValueError::new_err(format!("controller kind {kind:?}: {e}")))?;
        if let Some(id) = robot.filter(|id| *id != self.world.spec.robot_id(0)) {
            let spec = &self.world.spec;
            let index = (1..spec.robot_count())
                .find(|&i| spec.robot_id(i) == id)
                .ok_or_else(|| {
                    let ids: Vec<&str> =
                        (0..spec.robot_count()).map(|i| spec.robot_id(i)).collect();
                    PyKeyError::new_err(format!(
                        "{}: no robot {id:?} (its robots are {ids:?})",
                        self.world.file.display()
                    ))
                })?;
            let mut copy = self.clone();
            let path = format!("robots[{}].controller.kind", index - 1);
            copy.edit(&path, Some(toml::Value::String(kind.to_string())))?;
            return Ok(copy);
        }
        let world = with_controller(&self.world, parsed);
        let text =
            toml::to_string(&world.spec).map_err(|e| PyValueError::new_err(e.to_string()))?;
        // Validated from its new text, so that its SHA-256 is that text's, as after any edit.
        PyWorld::parse(&self.world.file.display().to_string(), text, self.embedded)
    }

    /// The world's name (`name` in the file, else the file stem).
    #[getter]
    fn name(&self) -> String {
        self.world.name()
    }

    /// The file it was read from (or the name given to `from_toml`).
    #[getter]
    fn file(&self) -> String {
        self.world.file.display().to_string()
    }

    /// The whole validated description, with every default filled in, as a dict.
    #[getter]
    fn spec<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let json = serde_json::to_string(&self.world.spec).expect("a world serialises");
        py.import("json")?.call_method1("loads", (json,))
    }

    /// The ids of the robots: `"robot"` for `[robot]`, then every `[[robots]]` id.
    #[getter]
    fn robot_ids(&self) -> Vec<String> {
        let spec = &self.world.spec;
        (0..spec.robot_count())
            .map(|i| spec.robot_id(i).to_string())
            .collect()
    }

    /// The world as TOML text (after any edits).
    fn to_toml(&self) -> String {
        self.text.clone()
    }

    /// Pickling (and `copy.deepcopy`) rebuilds the world from its text, as validated, with
    /// its file, name and (for a shipped world) the walks the package carries.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyAny>)> {
        let restore = py
            .import("proxemic._proxemic")?
            .getattr("_world_from_pickle")?;
        let args = (
            self.text.clone(),
            self.world.file.display().to_string(),
            self.world.spec.name.clone(),
            self.embedded.is_some(),
        )
            .into_pyobject(py)?
            .into_any();
        Ok((restore, args))
    }

    fn __repr__(&self) -> String {
        format!(
            "World({:?}, {} s, {} robot(s))",
            self.world.name(),
            self.world.spec.run.duration_s,
            self.world.spec.robot_count()
        )
    }
}

/// Reads and validates the world file at `path`.
#[pyfunction]
pub fn load_world(path: std::path::PathBuf) -> PyResult<PyWorld> {
    let text = std::fs::read_to_string(&path).map_err(|source| {
        world_error(world::WorldError::Io {
            file: path.clone(),
            source,
        })
    })?;
    PyWorld::parse(&path.display().to_string(), text, None)
}

/// The shipped world `name` (one of `worlds()`), as `worlds/<name>.toml` in the repository.
#[pyfunction]
pub fn shipped_world(name: &str) -> PyResult<PyWorld> {
    let (_, text) = SHIPPED.iter().find(|(n, _)| *n == name).ok_or_else(|| {
        let names: Vec<&str> = SHIPPED.iter().map(|(n, _)| *n).collect();
        PyKeyError::new_err(format!(
            "no shipped world {name:?}; the shipped worlds are {}",
            names.join(", ")
        ))
    })?;
    // Its replays read the walks the package carries, wherever Python runs.
    PyWorld::parse(
        &format!("worlds/{name}.toml"),
        text.to_string(),
        Some(WALKS),
    )
}

/// The names of the shipped worlds, sorted.
#[pyfunction]
pub fn worlds() -> Vec<&'static str> {
    SHIPPED.iter().map(|(n, _)| *n).collect()
}

/// The world a pickle of [`PyWorld`] holds (`World.__reduce__` names this function).
#[pyfunction]
#[pyo3(signature = (text, file, name, shipped))]
pub fn _world_from_pickle(
    text: String,
    file: String,
    name: Option<String>,
    shipped: bool,
) -> PyResult<PyWorld> {
    let mut world = PyWorld::parse(&file, text, shipped.then_some(WALKS))?;
    // An edited world keeps its first name (see `edit`), which its text may not hold.
    if name.is_some() {
        world.world.spec.name = name;
    }
    Ok(world)
}
