//! `Robot`'s dynamics: one method per row of the API table (`dh_core::api`), each the row's
//! recording over f64 (`dh_model::recordings`, what `RuntimeRobot` evaluates) for any DOF,
//! run over the rows of a batch in Rust with the GIL released, a large batch split over threads.

use crate::arrays::{common_batch, to_array, Rows};
use crate::robot::PyRobot;
use dh_model::chain::Chain;
use dh_model::recordings::{self, Inputs, Options};
use dh_model::Robot;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use std::borrow::Cow;
use std::sync::atomic::{AtomicUsize, Ordering};

/// A row's recording over f64: its outputs flat, in the order of its shape.
type Recording = fn(&Robot, &Chain, &Inputs<'_, f64>, &Options) -> Vec<f64>;

/// A row's output, as the API table names it.
#[derive(Clone, Copy, Debug)]
enum Output {
    Wrench,
    Momentum,
    JointVector,
    WrenchAndTorques,
    JointMatrix,
    PayloadRegressor,
    Capsules,
    JointAxes,
    Poses,
    Pose,
    Jacobian,
    LinearAngular,
}

impl Output {
    /// The shape of each array returned for one state (two for `WrenchAndTorques`, which
    /// returns a tuple).
    fn shapes(self, robot: &Robot) -> Vec<Vec<usize>> {
        let n = robot.dof();
        let capsules = robot
            .joints
            .iter()
            .filter(|j| j.link.capsule.is_some())
            .count();
        match self {
            Output::Wrench | Output::Momentum => vec![vec![6]],
            Output::JointVector => vec![vec![n]],
            Output::WrenchAndTorques => vec![vec![6], vec![n]],
            Output::JointMatrix => vec![vec![n, n]],
            Output::PayloadRegressor => vec![vec![6, dh_core::inertia::PARAMETERS]],
            Output::Capsules => vec![vec![capsules, 6]],
            Output::JointAxes => vec![vec![n, 6]],
            // [R | o], the top three rows of each homogeneous matrix.
            Output::Poses => vec![vec![n, 3, 4]],
            Output::Pose => vec![vec![3, 4]],
            Output::Jacobian => vec![vec![6, n]],
            Output::LinearAngular => vec![vec![6]],
        }
    }
}

/// Which field of [`Inputs`] an argument fills.
fn set_input<'a>(inputs: &mut Inputs<'a, f64>, name: &str, values: &'a [f64]) {
    match name {
        "q" => inputs.q = values,
        "qd" => inputs.qd = values,
        "qdd" => inputs.qdd = values,
        "tau" => inputs.tau = values,
        other => unreachable!("the API table has no input `{other}`"),
    }
}

/// Threads a batch may use; 0: as many as the machine has (`std::thread::available_parallelism`).
static THREADS: AtomicUsize = AtomicUsize::new(0);

/// Fewer states than this per thread are evaluated on fewer threads: starting one costs about
/// as much as some tens of states.
const STATES_PER_THREAD: usize = 512;

/// The number of threads a batch uses (`dh_dynamics.set_threads`): by default as many as the
/// machine has, 1 to evaluate every batch on the calling thread.
#[pyfunction]
#[pyo3(signature = (threads = None))]
pub fn set_threads(threads: Option<usize>) -> PyResult<()> {
    match threads {
        Some(0) => Err(PyValueError::new_err(
            "threads must be at least 1 (None: as many as the machine has)",
        )),
        Some(count) => {
            THREADS.store(count, Ordering::Relaxed);
            Ok(())
        }
        None => {
            THREADS.store(0, Ordering::Relaxed);
            Ok(())
        }
    }
}

/// The number of threads a large batch is split over (`set_threads`).
#[pyfunction]
pub fn threads() -> usize {
    match THREADS.load(Ordering::Relaxed) {
        0 => std::thread::available_parallelism().map_or(1, |n| n.get()),
        count => count,
    }
}

/// One call's states: their inputs, the row's recording and the lengths of its outputs.
struct Batch<'a> {
    robot: &'a Robot,
    chain: &'a Chain,
    recording: Recording,
    names: Vec<&'a str>,
    values: Vec<Cow<'a, [f64]>>,
    payload: Option<[f64; dh_core::inertia::PARAMETERS]>,
    lengths: Vec<usize>,
}

impl Batch<'_> {
    /// Evaluates states `first..first + count` into `parts` (one slice per output part, `count`
    /// times its length).
    fn run(&self, first: usize, count: usize, parts: &mut [&mut [f64]]) -> Result<(), String> {
        let n = self.robot.dof();
        let zeros = vec![0.0; n];
        let options = Options::default();
        for k in 0..count {
            let state = first + k;
            let mut inputs = Inputs::zeros(&zeros);
            inputs.payload = self.payload;
            for (name, values) in self.names.iter().zip(&self.values) {
                set_input(&mut inputs, name, &values[state * n..(state + 1) * n]);
            }
            let flat = (self.recording)(self.robot, self.chain, &inputs, &options);
            if flat.len() != self.lengths.iter().sum::<usize>() {
                return Err(format!(
                    "internal error: the recording gave {} values, not {:?}",
                    flat.len(),
                    self.lengths
                ));
            }
            let mut rest = flat.as_slice();
            for (part, &length) in parts.iter_mut().zip(&self.lengths) {
                let (values, tail) = rest.split_at(length);
                part[k * length..(k + 1) * length].copy_from_slice(values);
                rest = tail;
            }
        }
        Ok(())
    }

    /// Every one of `states` states, split over `threads` threads in contiguous runs.
    fn run_all(&self, states: usize, threads: usize) -> Result<Vec<Vec<f64>>, String> {
        let mut results: Vec<Vec<f64>> = (self.lengths.iter())
            .map(|length| vec![0.0; states * length])
            .collect();
        let threads = threads.clamp(1, states.div_ceil(STATES_PER_THREAD).max(1));
        let per_thread = states.div_ceil(threads);
        // Each thread's share of every output part.
        let mut shares: Vec<Vec<&mut [f64]>> = (0..threads).map(|_| Vec::new()).collect();
        for (result, &length) in results.iter_mut().zip(&self.lengths) {
            let mut rest = result.as_mut_slice();
            for (t, share) in shares.iter_mut().enumerate() {
                let count = per_thread.min(states.saturating_sub(t * per_thread));
                let (head, tail) = std::mem::take(&mut rest).split_at_mut(count * length);
                share.push(head);
                rest = tail;
            }
        }
        std::thread::scope(|scope| {
            let mut shares = shares.into_iter().enumerate();
            let (_, mut own) = shares.next().expect("at least one thread");
            let others: Vec<_> = shares
                .map(|(t, mut share)| {
                    let first = t * per_thread;
                    let count = per_thread.min(states.saturating_sub(first));
                    scope.spawn(move || self.run(first, count, &mut share))
                })
                .collect();
            let mine = self.run(0, per_thread.min(states), &mut own);
            (others.into_iter())
                .map(|handle| {
                    handle
                        .join()
                        .map_err(|_| "a batch's thread panicked".to_owned())?
                })
                .chain(std::iter::once(mine))
                .collect::<Result<(), String>>()
        })?;
        Ok(results)
    }
}

/// Evaluates `recording` at each state of the arguments (named as in the API table), with the
/// robot's payload where the row has a payload variant (`carries`).
fn evaluate<'py>(
    py: Python<'py>,
    robot: &PyRobot,
    arguments: &[(&'static str, &Bound<'py, PyAny>)],
    output: Output,
    carries: bool,
    recording: Recording,
) -> PyResult<Bound<'py, PyAny>> {
    let n = robot.robot.dof();
    let rows = (arguments.iter())
        .map(|(name, value)| Rows::read(value, name, n, "one per joint"))
        .collect::<PyResult<Vec<_>>>()?;
    let batch = common_batch(&rows)?;
    let shapes = output.shapes(&robot.robot);
    let work = Batch {
        robot: &robot.robot,
        chain: &robot.chain,
        recording,
        names: rows.iter().map(Rows::name).collect(),
        values: rows.iter().map(Rows::values).collect(),
        payload: if carries {
            robot.payload_parameters()
        } else {
            None
        },
        lengths: shapes.iter().map(|s| s.iter().product()).collect(),
    };
    let threads = threads();
    let results = py
        .detach(|| work.run_all(batch.unwrap_or(1), threads))
        .map_err(PyRuntimeError::new_err)?;
    let mut arrays = (results.into_iter().zip(&shapes))
        .map(|(values, shape)| to_array(py, values, batch, shape))
        .collect::<PyResult<Vec<_>>>()?;
    if arrays.len() == 1 {
        Ok(arrays.remove(0))
    } else {
        Ok(PyTuple::new(py, arrays)?.into_any())
    }
}

/// The methods, from the rows of the API table.
macro_rules! python_functions {
    ($({
        name: $name:ident,
        with_payload: $with_payload:tt,
        inputs: [$($input:ident),*],
        output: $output:tt,
        kind: $kind:ident,
        variants: $variants:tt,
        default: $default:tt,
        doc: $doc:literal,
    })*) => {
        #[pymethods]
        impl PyRobot {
            $(
                #[doc = $doc]
                #[doc = ""]
                #[doc = python_functions!(@shapes $output)]
                fn $name<'py>(
                    &self,
                    py: Python<'py>,
                    $($input: &Bound<'py, PyAny>),*
                ) -> PyResult<Bound<'py, PyAny>> {
                    evaluate(
                        py,
                        self,
                        &[$((stringify!($input), $input)),*],
                        python_functions!(@output $output),
                        python_functions!(@carries $with_payload),
                        recordings::$name::<f64>,
                    )
                }
            )*
        }
    };
    (@carries []) => { false };
    (@carries [$with_payload:ident]) => { true };
    (@output [Wrench]) => { Output::Wrench };
    (@output [Momentum]) => { Output::Momentum };
    (@output [JointVector $label:ident]) => { Output::JointVector };
    (@output [WrenchAndTorques]) => { Output::WrenchAndTorques };
    (@output [JointMatrix $label:ident]) => { Output::JointMatrix };
    (@output [PayloadRegressor]) => { Output::PayloadRegressor };
    (@output [Capsules]) => { Output::Capsules };
    (@output [JointAxes]) => { Output::JointAxes };
    (@output [Poses]) => { Output::Poses };
    (@output [Pose]) => { Output::Pose };
    (@output [Jacobian]) => { Output::Jacobian };
    (@output [LinearAngular]) => { Output::LinearAngular };
    (@shapes [Wrench]) => {
        "Returns shape (6,) for (N,) inputs, (k, 6) for (k, N) inputs: [fx, fy, fz, mx, my, mz]."
    };
    (@shapes [Momentum]) => {
        "Returns shape (6,) for (N,) inputs, (k, 6) for (k, N) inputs: the linear momentum \
         [px, py, pz] (kg*m/s), then the angular momentum about the origin of {S} [lx, ly, lz] \
         (kg*m^2/s), in {S}."
    };
    (@shapes [JointVector $label:ident]) => {
        "Returns shape (N,) for (N,) inputs, (k, N) for (k, N) inputs."
    };
    (@shapes [WrenchAndTorques]) => {
        "Returns a tuple (wrench, torques) of shapes (6,) and (N,), or (k, 6) and (k, N)."
    };
    (@shapes [JointMatrix $label:ident]) => {
        "Returns shape (N, N) for (N,) inputs, (k, N, N) for (k, N) inputs."
    };
    (@shapes [PayloadRegressor]) => {
        "Returns shape (6, 10), or (k, 6, 10): rows fx..mz, columns the payload's parameters \
         (the layout of `Robot.payload`)."
    };
    (@shapes [Capsules]) => {
        "Returns shape (C, 6), or (k, C, 6): for each of the C links with a capsule \
         (`capsule_links`, radii `capsule_radii`), its end points [from x, y, z, to x, y, z]."
    };
    (@shapes [JointAxes]) => {
        "Returns shape (N, 6), or (k, N, 6): each joint's axis as [point x, y, z, direction x, \
         y, z] (`joint_types` says which turn and which slide)."
    };
    (@shapes [Poses]) => {
        "Returns shape (N, 3, 4), or (k, N, 3, 4): each link frame {i} in {S} as [R | o], the \
         rotation's columns its axes and o its origin (m): the top three rows of its \
         homogeneous matrix."
    };
    (@shapes [Pose]) => {
        "Returns shape (3, 4), or (k, 3, 4): [R | o] in {S}, the top three rows of the \
         homogeneous matrix (o in m)."
    };
    (@shapes [Jacobian]) => {
        "Returns shape (6, N), or (k, 6, N): rows vx, vy, vz (m/s), wx, wy, wz (rad/s) in {S} \
         per unit of each joint's velocity."
    };
    (@shapes [LinearAngular]) => {
        "Returns shape (6,), or (k, 6): the linear acceleration (m/s^2), then the angular \
         acceleration (rad/s^2), in {S}."
    };
}

dh_core::robot_api!(python_functions);
