//! The case study as studies, one module each, with one convention: `run` computes the study's
//! result, `print` writes its tables and lines to standard output, and `summary` gives its part
//! of `summary.json`, an object of top-level keys that [`crate::report::summary_text`] merges
//! with the other studies' parts.
//!
//! - [`compensation`]: the compensation's errors against the simulated sensor, the article's
//!   Table 2;
//! - [`collision`]: detection by the base sensor with the exact model;
//! - [`mismatch`]: the same on a robot that differs from its file, with raised thresholds and
//!   with the model identified from it;
//! - [`clean_logs`]: identification on clean logs of two arms against plain least squares on
//!   the same rows, and what a base sensor cannot see;
//! - [`identification`]: identification from the controller's logs of robots further off
//!   their file, held-out residuals, detection with the identified models;
//! - [`drive_identification`]: identification from joint torques on logs as controllers
//!   write them (a Panda, and a KUKA with motor-side torques), held-out torques per joint;
//! - [`carrying`]: payloads announced, estimated and adopted, contacts while carrying;
//! - [`fused`]: detection fusing the base sensor with the drives' torques;
//! - [`measured`]: the same from measured signals only (the real sensor, motor encoders, drive
//!   torques; no commanded velocity or acceleration), the base momentum monitor on an
//!   identified file.
//!
//! The studies of the base sensor (collision, mismatch, identification, carrying, fused) run
//! under the ideal and under the real sensor ([`crate::data::Sensor`]).

pub mod carrying;
pub mod clean_logs;
pub mod collision;
pub mod compensation;
pub mod drive_identification;
pub mod fused;
pub mod identification;
pub mod measured;
pub mod mismatch;
