//! quadest: a testbench for online parameter estimation of quadrotors.
//!
//! A rapier quadrotor ([`quadest_sim`]) flies a YAML [`scenario`] in closed loop; simulated sensors feed the online
//! estimators of [`quadest_estimator`]; ground truth and estimates are recorded ([`trace`], [`recording`]) and
//! judged against the scenario's expectations ([`summary`]), every error by the one metric of [`metric`].

#![allow(
    rustdoc::broken_intra_doc_links,
    reason = "units are written in brackets ([s], [m/s]); these doc comments also become JSON-Schema descriptions, where escapes would show"
)]

pub mod atomic;
pub mod bank;
pub mod bench;
pub mod field_error;
pub mod flightlog;
pub mod import;
pub mod labels;
#[cfg(test)]
mod layering;
pub mod mc;
pub mod metric;
pub mod outcome;
pub mod plausibility;
pub mod recording;
pub mod replay;
pub mod runner;
pub mod scenario;
pub mod sensors;
pub mod soundness;
pub mod summary;
pub mod trace;
pub mod vehicle_file;
