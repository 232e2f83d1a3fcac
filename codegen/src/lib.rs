//! Everything behind `dh_robot!` that needs the symbolic scalar or tokens: the validated model
//! from `dh-model` -> symbolic Newton-Euler (recorded) -> simplified expression graph ->
//! straight-line statements (rendered) -> Rust tokens (generated). Ordinary library code,
//! testable without the macro.

pub mod base_regressor;
pub mod emit;
pub mod expand;
pub mod generate;
pub mod record;
pub mod render;
pub mod symbolic;
mod twice;
pub mod variants;
pub mod vector_trees;

pub use dh_model::{parse_robot, Robot};
pub use generate::{generate, pretty, stub, Source};
pub use record::{op_counts, record, Function, OpCount, Recorded};
