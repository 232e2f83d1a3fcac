//! Everything behind `dh_robot!` that needs the symbolic scalar or tokens: the validated model
//! from `dh-model` -> each function of the API table recorded (its recording in
//! `dh_model::recordings`, over the symbolic scalar) -> simplified expression graph ->
//! straight-line statements (rendered) -> Rust tokens (generated). Ordinary library code,
//! testable without the macro.
//!
//! Modules, in pipeline order; each imports only modules above it:
//!
//! - `tokens`: rendered text as tokens;
//! - [`symbolic`]: the scalar that records, a hash-consed expression graph;
//! - [`api`]: the table of generated functions (`dh_core::api`) as data, and [`Function`];
//! - [`record`](mod@record): a function's recording, the cheapest of its options, and operation counts;
//! - [`render`]: a recorded graph as named straight-line statements;
//! - [`vector_trees`], [`emit`]: a rendered body as tokens for f64, f32 or lanes;
//! - `emitter`, `multiversion`: the parts of an item that follow from a row (arguments,
//!   result types and values), and bodies compiled in copies per instruction set;
//! - `functions`, [`variants`], [`base_regressor`]: the generated functions;
//! - [`generate`](mod@generate): the driver over the table; `stub`: the same signatures for a file with
//!   errors; [`expand`]: the macro's entry.

pub mod api;
pub mod base_regressor;
pub mod emit;
mod emitter;
pub mod expand;
mod functions;
pub mod generate;
mod multiversion;
pub mod record;
pub mod render;
mod stub;
pub mod symbolic;
mod tokens;
pub mod variants;
pub mod vector_trees;

pub use api::Function;
pub use dh_model::{parse_robot, Robot};
pub use generate::{generate, pretty, Source};
pub use record::{op_counts, record, OpCount, Recorded};
pub use stub::stub;
