//! quadest-sim's integration tests in one binary: a binary per file would link the crate 9 times
//! (issue 13: a clean build a newcomer can wait for). Run one file's tests with `cargo test --test it <file>::`.

mod closed_loop;
mod excitation_signals;
mod excitation_trajectory;
mod physics_laws;
mod sensors_attitude;
mod sensors_config;
mod sensors_dlpf;
mod sensors_mocap;
mod sensors_mpu6050;
