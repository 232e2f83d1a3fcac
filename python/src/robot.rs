//! `dh_dynamics.Robot`: a robot read as `dh_robot!` and the `dh` command read it (a robot
//! file, a URDF, a robot file that refers to one, or a file bundled with dh-dynamics by its
//! bare name), with the payload it carries, if any. Its dynamics are in `functions.rs`.

use crate::arrays::float_array;
use crate::bundled;
use crate::errors::robot_file_error;
use dh_core::Payload;
use dh_model::chain::Chain;
use dh_model::diagnostics::{KeyPath, Problem};
use dh_model::robot_file::to_yaml;
use dh_model::urdf::{parse_urdf, JointPosition, LockHint, UrdfOptions};
use dh_model::{load_robot, FileError, JointKind, Robot};
use numpy::{PyArray1, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::{Path, PathBuf};

/// A robot (its links, joints, sensor pose and drives) evaluated by the runtime model of
/// dh-dynamics: the same recursion over float64 as `RuntimeRobot` in Rust.
///
/// `Robot(path)` reads a robot file (`.yaml`), a URDF (`.urdf`, or any file whose text is
/// XML) or a robot file that refers to a URDF; a bare file name that is not in the working
/// directory names one of the robot files bundled with dh-dynamics (`BUNDLED_ROBOTS`), as in
/// `dh_robot!("kuka_kr1000.yaml")`. For a URDF, `tip` names the link its chain ends at
/// (default: the end of the one chain of moving joints) and `lock` holds joints at positions
/// (`{"finger_joint": 0.0}`, rad or m), and `name` replaces the URDF's `<robot name>` (which
/// must make a Rust type name), as `dh convert --tip --lock --name`. A file with errors raises `RobotFileError`, each problem
/// located (`file:line:column: key.path: what is wrong`).
///
/// Joint vectors are float64 arrays of shape `(N,)` for one state or `(k, N)` for `k` states;
/// results have the same leading axis. Units are SI (rad, m, N, N*m); wrenches are
/// `[fx, fy, fz, mx, my, mz]` on the sensor in its frame {S}, moment about its origin.
#[pyclass(name = "Robot", module = "dh_dynamics", frozen)]
pub struct PyRobot {
    pub robot: Robot,
    pub chain: Chain,
    /// What `with_payload` fixed to the last link.
    pub payload: Option<Payload>,
    /// The file it was read from, as given (or `<string>`).
    source: String,
}

impl PyRobot {
    fn new(robot: Robot, source: String) -> Self {
        let chain = Chain::new(&robot);
        PyRobot {
            robot,
            chain,
            payload: None,
            source,
        }
    }

    /// The payload's ten parameters about {N}, for the rows that carry it.
    pub fn payload_parameters(&self) -> Option<[f64; dh_core::inertia::PARAMETERS]> {
        self.payload.as_ref().map(Payload::parameters)
    }

    /// A copy of the robot model (for identification), without the payload.
    pub fn model(&self) -> &Robot {
        &self.robot
    }

    pub fn from_robot(robot: Robot, source: String) -> Self {
        PyRobot::new(robot, source)
    }
}

/// The robot at `path`: there, or for a bare name found nowhere, the bundled file of that name.
/// `urdf` applies to a URDF's path (a robot file, or one that refers to a URDF, says its own).
fn load(path: &Path, urdf: &UrdfOptions) -> Result<(Robot, String), FileError> {
    let shown = path.to_string_lossy().into_owned();
    let for_urdf = urdf.tip.is_some() || !urdf.locked.is_empty() || urdf.name.is_some();
    let not_for_a_robot_file = || {
        FileError::single(
            &shown,
            Problem::at(
                &KeyPath::root(),
                "tip=, lock= and name= are for a URDF's path; a robot file (or one that refers \
                 to a URDF, with its own `tip:`, `locked:` and `name:`) says everything itself",
            ),
        )
    };
    let bare = !shown.contains(['/', '\\']);
    if path.exists() || !bare {
        let loaded = load_robot(&shown, path, urdf)?;
        let is_urdf = loaded.conversion.is_some() && loaded.files.len() == 1;
        if for_urdf && !is_urdf {
            return Err(not_for_a_robot_file());
        }
        return Ok((loaded.robot, shown));
    }
    match bundled::bundled(&shown) {
        Some(_) if for_urdf => Err(not_for_a_robot_file()),
        Some(text) => Ok((Robot::parse(&shown, text)?, format!("{shown} (bundled)"))),
        None => Err(FileError::single(
            &shown,
            Problem::at(
                &KeyPath::root(),
                format!(
                    "no robot file `{shown}`: not in the working directory ({}), nor among the \
                     robot files bundled with dh-dynamics ({})",
                    std::env::current_dir()
                        .map(|d| d.display().to_string())
                        .unwrap_or_else(|_| "unknown".into()),
                    bundled::names()
                ),
            ),
        )),
    }
}

/// What `tip=`, `lock=` and `name=` say of a URDF, as `dh convert --tip --lock --name` do.
fn urdf_options(
    tip: Option<String>,
    lock: Option<&Bound<'_, PyDict>>,
    name: Option<String>,
) -> PyResult<UrdfOptions> {
    let items = match lock {
        Some(lock) => lock.items().extract::<Vec<(String, f64)>>().map_err(|_| {
            PyValueError::new_err("lock: expected a dict of joint names to positions (rad or m)")
        })?,
        None => Vec::new(),
    };
    let locked = (items.into_iter())
        .map(|(joint, position)| {
            if !position.is_finite() {
                return Err(PyValueError::new_err(format!(
                    "lock: the position of `{joint}` is {position}, not a finite number"
                )));
            }
            let position = JointPosition {
                radians: position,
                metres: position,
            };
            Ok((joint, position))
        })
        .collect::<PyResult<Vec<_>>>()?;
    Ok(UrdfOptions {
        tip,
        locked,
        name,
        lock_hint: LockHint::Keyword,
        ..UrdfOptions::default()
    })
}

/// Three or six numbers, for `with_payload`.
fn fixed<const K: usize>(value: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; K]> {
    let array = float_array(value, name)?;
    let values = array.as_array();
    if array.shape() != [K] {
        return Err(PyValueError::new_err(format!(
            "{name}: expected {K} values, got shape {}",
            crate::arrays::shape_text(array.shape())
        )));
    }
    Ok(core::array::from_fn(|i| values[i]))
}

#[pymethods]
impl PyRobot {
    #[new]
    #[pyo3(signature = (path, *, tip = None, lock = None, name = None))]
    fn py_new(
        py: Python<'_>,
        path: PathBuf,
        tip: Option<String>,
        lock: Option<&Bound<'_, PyDict>>,
        name: Option<String>,
    ) -> PyResult<Self> {
        let options = urdf_options(tip, lock, name)?;
        let (robot, source) = py
            .detach(|| load(&path, &options))
            .map_err(|e| robot_file_error(py, &e))?;
        Ok(PyRobot::new(robot, source))
    }

    /// A robot from the text of a robot file, or of a URDF (text starting with `<`, with
    /// `tip` and `lock` as for a URDF's path); messages name it `<string>`. A robot file that
    /// refers to a URDF must be read from its path.
    #[staticmethod]
    #[pyo3(signature = (text, *, tip = None, lock = None, name = None))]
    fn from_str(
        py: Python<'_>,
        text: &str,
        tip: Option<String>,
        lock: Option<&Bound<'_, PyDict>>,
        name: Option<String>,
    ) -> PyResult<Self> {
        const SHOWN: &str = "<string>";
        let options = urdf_options(tip, lock, name)?;
        let robot = if text
            .trim_start_matches('\u{feff}')
            .trim_start()
            .starts_with('<')
        {
            parse_urdf(SHOWN, text, &options).map(|c| c.robot)
        } else if options.tip.is_some() || !options.locked.is_empty() || options.name.is_some() {
            return Err(PyValueError::new_err(
                "tip=, lock= and name= are for a URDF; this text is a robot file",
            ));
        } else {
            Robot::parse(SHOWN, text)
        };
        robot
            .map(|robot| PyRobot::new(robot, SHOWN.into()))
            .map_err(|e| robot_file_error(py, &e))
    }

    /// The number of joints N.
    #[getter]
    fn dof(&self) -> usize {
        self.robot.dof()
    }

    /// The robot's `name`.
    #[getter]
    fn name(&self) -> &str {
        &self.robot.name
    }

    /// The joints' names, base to tip.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.robot.joints.iter().map(|j| j.name.clone()).collect()
    }

    /// Each joint's type, `"revolute"` or `"prismatic"`.
    #[getter]
    fn joint_types(&self) -> Vec<&'static str> {
        (self.robot.joints.iter())
            .map(|j| match j.kind {
                JointKind::Revolute => "revolute",
                JointKind::Prismatic => "prismatic",
            })
            .collect()
    }

    /// The mass of the base link and every link, kg (the payload is not included).
    #[getter]
    fn total_mass(&self) -> f64 {
        self.robot.total_mass()
    }

    /// Gravity in the base frame {0}, m/s^2, shape (3,).
    #[getter]
    fn gravity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.robot.gravity.as_slice())
    }

    /// The indices of the joints whose links have a capsule: the rows of `capsules(q)`.
    #[getter]
    fn capsule_links(&self) -> Vec<usize> {
        (self.robot.joints.iter().enumerate())
            .filter(|(_, j)| j.link.capsule.is_some())
            .map(|(i, _)| i)
            .collect()
    }

    /// The radius of each capsule, m, in the order of `capsule_links`.
    #[getter]
    fn capsule_radii<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let radii: Vec<f64> = (self.robot.joints.iter())
            .filter_map(|j| j.link.capsule.as_ref().map(|c| c.radius))
            .collect();
        PyArray1::from_vec(py, radii)
    }

    /// The payload's ten inertial parameters about {N} (`m, m*c, the inertia about the
    /// origin of {N}`, the layout of `payload_regressor`'s columns), or None.
    #[getter]
    fn payload<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.payload_parameters()
            .map(|p| PyArray1::from_slice(py, &p))
    }

    /// The same robot carrying a payload fixed to its last link (replacing any it carried):
    /// `mass` in kg; `com` (3,) in m in the last link's frame {N} (the frame its `com` is
    /// given in); `inertia` (6,) `[xx, yy, zz, xy, xz, yz]` in kg*m^2 about the payload's
    /// centre of mass, axes of {N}. Every function with a payload variant then includes it.
    /// Raises ValueError for a negative mass, non-finite values or an impossible inertia.
    #[pyo3(signature = (mass, com, inertia))]
    fn with_payload(
        &self,
        mass: f64,
        com: &Bound<'_, PyAny>,
        inertia: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let payload = Payload::new(
            mass,
            fixed::<3>(com, "com")?,
            fixed::<6>(inertia, "inertia")?,
        )
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(PyRobot {
            robot: self.robot.clone(),
            chain: self.chain.clone(),
            payload: Some(payload),
            source: self.source.clone(),
        })
    }

    /// The robot as a robot file (YAML), as `dh convert` writes it; `name` and `description`
    /// default to the robot's own. The payload is not written.
    #[pyo3(signature = (name = None, description = None))]
    fn to_robot_file(&self, name: Option<&str>, description: Option<&str>) -> String {
        to_yaml(
            &self.robot,
            name.unwrap_or(&self.robot.name),
            description
                .or(self.robot.description.as_deref())
                .unwrap_or(""),
        )
    }

    pub fn __repr__(&self) -> String {
        let payload = match &self.payload {
            Some(p) => format!(", payload {} kg", p.mass()),
            None => String::new(),
        };
        format!(
            "Robot('{}': {} joints, {} kg, from {}{payload})",
            self.robot.name,
            self.robot.dof(),
            self.robot.total_mass(),
            self.source
        )
    }
}
