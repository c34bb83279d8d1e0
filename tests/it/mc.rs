//! Monte Carlo studies are deterministic whatever the thread count, sharding, interruption or batching:
//! `--jobs 1` and `--jobs 2` give byte-identical files, merged shards equal the unsharded study, a killed study
//! completed with `--resume` equals an uninterrupted one, and a run flown in a batch equals the same run alone.

#![allow(clippy::unwrap_used, reason = "integration test: a panic is the failure report")]

use std::io::{BufRead as _, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use nalgebra::Vector3;
use quadest::runner::{BATCH_SPACING_M, RunOptions, run_batch};
use quadest::scenario::Scenario;

const QUADEST: &str = env!("CARGO_BIN_EXE_quadest");

const STUDY: &str = "name: mc-test
duration_s: 3
seed: 11
controller: {feedback: sensors}
excitation:
  reference:
    - {kind: figure8, centre_world_m: [0, 0, 1.5], amplitude_x_m: 0.5, amplitude_y_m: 0.3, period_s: 6, ramp_s: 1}
estimators:
  - {name: adaptive, law: {kind: adaptive}}
  - {name: rls, law: {kind: rls}}
expect:
  - kind: no_crash
monte_carlo:
  runs: 70
  vary:
    vehicle.mass_kg: {uniform: [0.2, 0.3]}
    sensors.noise_scale: {log_normal: [1.0, 0.5]}
    vehicle.inertia_kg_m2[0]: {normal: [0.033, 0.001]}
";

fn workdir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("quadest-mc-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn study_file(dir: &Path) -> PathBuf {
    let p = dir.join("study.yaml");
    std::fs::write(&p, STUDY).unwrap();
    p
}

fn mc(args: &[&str]) -> std::process::Output {
    let out = Command::new(QUADEST).args(args).output().unwrap();
    assert!(
        out.status.code() == Some(0) || out.status.code() == Some(1),
        "quadest {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn files(dir: &Path) -> [Vec<u8>; 3] {
    ["runs.csv", "curves.csv", "summary.json"].map(|f| std::fs::read(dir.join(f)).unwrap())
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

#[test]
fn jobs_do_not_change_the_results() {
    let w = workdir("jobs");
    let study = study_file(&w);
    let (one, two) = (w.join("one"), w.join("two"));
    mc(&["mc", s(&study), "--jobs", "1", "--out", s(&one)]);
    mc(&["mc", s(&study), "--jobs", "2", "--out", s(&two)]);
    let (a, b) = (files(&one), files(&two));
    assert_eq!(a[0], b[0], "runs.csv differs between --jobs 1 and --jobs 2");
    assert_eq!(a[1], b[1], "curves.csv differs");
    assert_eq!(a[2], b[2], "summary.json differs");
    let rows = String::from_utf8_lossy(&a[0]).lines().count();
    assert_eq!(rows, 71, "header + 70 runs");
}

#[test]
fn merged_shards_equal_the_unsharded_study() {
    let w = workdir("shards");
    let study = study_file(&w);
    let whole = w.join("whole");
    mc(&["mc", s(&study), "--out", s(&whole)]);
    let mut parts = Vec::new();
    for k in 1..=3 {
        let d = w.join(format!("shard{k}"));
        mc(&["mc", s(&study), "--shard", &format!("{k}/3"), "--out", s(&d)]);
        parts.push(d);
    }
    let merged = w.join("merged");
    let mut args = vec!["mc-merge"];
    args.extend(parts.iter().map(|p| s(p)));
    args.extend(["--out", s(&merged)]);
    mc(&args);
    assert_eq!(files(&whole), files(&merged));
    // Issue 15: merging a folder with itself is a usage error (exit 2), not an I/O failure (exit 3).
    let twice = Command::new(QUADEST)
        .args(["mc-merge", s(&parts[0]), s(&parts[0]), "--out", s(&w.join("twice"))])
        .output()
        .unwrap();
    assert_eq!(twice.status.code(), Some(2), "{}", String::from_utf8_lossy(&twice.stderr));
    assert!(String::from_utf8_lossy(&twice.stderr).contains("appears in two folders"));
    assert_eq!(std::fs::read(whole.join("study.json")).unwrap(), std::fs::read(merged.join("study.json")).unwrap());
}

#[test]
fn a_killed_study_resumed_equals_an_uninterrupted_one() {
    let w = workdir("resume");
    let study = study_file(&w);
    let whole = w.join("whole");
    mc(&["mc", s(&study), "--jobs", "1", "--out", s(&whole)]);

    // A real kill: start the study, wait for its first progress line (a batch is on disk), kill it.
    let killed = w.join("killed");
    let mut child = Command::new(QUADEST)
        .args(["mc", s(&study), "--jobs", "1", "--out", s(&killed)])
        .stderr(Stdio::piped())
        .stdout(Stdio::null())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(child.stderr.take().unwrap()).read_line(&mut line).unwrap();
    let _ = child.kill();
    let _ = child.wait();
    let partial = std::fs::read_to_string(killed.join("runs.csv")).unwrap().lines().count();
    // Also cut the last row in half, as a kill in the middle of a write would.
    let runs_csv = killed.join("runs.csv");
    let mut text = std::fs::read_to_string(&runs_csv).unwrap();
    if partial > 2 {
        let cut = text.len() - 40;
        text.truncate(cut);
        std::fs::write(&runs_csv, text).unwrap();
    }
    // Without --resume the folder is not touched.
    let refused = Command::new(QUADEST).args(["mc", s(&study), "--out", s(&killed)]).output().unwrap();
    assert_ne!(refused.status.code(), Some(0));
    mc(&["mc", s(&study), "--jobs", "2", "--out", s(&killed), "--resume"]);
    assert_eq!(files(&whole), files(&killed), "resumed study differs (it had {partial} lines when killed)");

    // Issue 15: a cut inside the last cell of the last row can leave a shorter number that still parses; that row
    // must be flown again, not kept truncated.
    let cut_cell = w.join("cut-cell");
    std::fs::create_dir_all(&cut_cell).unwrap();
    for f in ["study.json", "runs.csv", "curves.csv"] {
        std::fs::copy(whole.join(f), cut_cell.join(f)).unwrap();
    }
    let mut text = std::fs::read_to_string(cut_cell.join("runs.csv")).unwrap();
    text.truncate(text.len() - 2); // the newline and the last character of the last cell
    std::fs::write(cut_cell.join("runs.csv"), text).unwrap();
    mc(&["mc", s(&study), "--jobs", "1", "--out", s(&cut_cell), "--resume"]);
    assert_eq!(files(&whole), files(&cut_cell), "a row cut inside its last cell was kept");

    // A cell of the last row that is not a number (a torn write elsewhere in the row) is caught cell by cell.
    let bad_cell = w.join("bad-cell");
    std::fs::create_dir_all(&bad_cell).unwrap();
    for f in ["study.json", "runs.csv", "curves.csv"] {
        std::fs::copy(whole.join(f), bad_cell.join(f)).unwrap();
    }
    let text = std::fs::read_to_string(bad_cell.join("runs.csv")).unwrap();
    let (head, last) = text.trim_end().rsplit_once('\n').unwrap();
    let mut cells: Vec<String> = last.split(',').map(String::from).collect();
    let last_cell = cells.len() - 1;
    cells[last_cell] = "0.1x".into();
    std::fs::write(bad_cell.join("runs.csv"), format!("{head}\n{}\n", cells.join(","))).unwrap();
    mc(&["mc", s(&study), "--jobs", "1", "--out", s(&bad_cell), "--resume"]);
    assert_eq!(files(&whole), files(&bad_cell), "a row with a malformed cell was kept");
}

#[test]
fn bad_distribution_paths_are_rejected_with_their_name() {
    let w = workdir("paths");
    for (path, needle) in [
        ("vehicle.mass_g", "no field \"vehicle.mass_g\""),
        ("rotors.layout", "rotors.layout is not a numeric field"),
        ("vehicle.inertia_kg_m2[3]", "vehicle.inertia_kg_m2[3] is out of range"),
        ("physics.rate_hz", "physics settings"),
    ] {
        let text = STUDY.replace("vehicle.mass_kg: {uniform: [0.2, 0.3]}", &format!("{path}: {{uniform: [0.2, 0.3]}}"));
        let p = w.join("bad.yaml");
        std::fs::write(&p, text).unwrap();
        let out = Command::new(QUADEST).args(["mc", s(&p), "--out", s(&w.join("o"))]).output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{path}: {stderr}");
        assert!(stderr.contains(needle) && stderr.contains("monte_carlo.vary"), "{path}: {stderr}");
    }
}

/// Vehicles in one world never interact: a run flown in a batch of three equals the same run flown alone at the
/// same origin, bit for bit.
#[test]
fn a_run_in_a_batch_equals_the_run_alone() {
    let scenario = Scenario::from_yaml(STUDY, "study.yaml").unwrap();
    let mut heavy = scenario.clone();
    heavy.vehicle.mass_kg = 0.3;
    let options = |seed| RunOptions { run_seed: seed, record: true, ..RunOptions::default() };
    let origins = [0.0, 1.0, 2.0].map(|k| Vector3::new(k * BATCH_SPACING_M, 0.0, 0.0));
    let batch = run_batch(&[(&heavy, options(1)), (&scenario, options(2)), (&heavy, options(3))], &origins).unwrap();
    let alone = run_batch(&[(&scenario, options(2))], &origins[1..2]).unwrap();
    assert_eq!(format!("{:?}", batch[1].trace), format!("{:?}", alone[0].trace));
    assert_eq!(format!("{:?}", batch[1].estimators), format!("{:?}", alone[0].estimators));
}

/// Issue 14: a study can vary the controller's own model through the field paths, e.g. a nominal mass 30 % either
/// side of the truth, while the vehicle stays as it is.
#[test]
fn a_study_varies_the_controller_model() {
    let text = STUDY.replace(
        "    vehicle.mass_kg: {uniform: [0.2, 0.3]}\n",
        "    controller.model.mass_factor: {uniform: [0.7, 1.3]}\n    controller.model.inertia_factor[2]: {choice: [0.5, 2.0]}\n",
    );
    let scenario = Scenario::from_yaml(&text, "study.yaml").unwrap();
    let study = quadest::mc::Study::new(&scenario, &text, "study.yaml", Some(4)).unwrap();
    let varied = study.varied();
    let factor_at = varied.iter().position(|f| f == "controller.model.mass_factor").unwrap();
    let inertia_at = varied.iter().position(|f| f == "controller.model.inertia_factor[2]").unwrap();
    for i in 0..4 {
        let (values, s) = study.sample(i);
        let s = s.unwrap();
        assert_eq!(s.controller.model.mass_factor, values[factor_at]);
        assert!((0.7..1.3).contains(&s.controller.model.mass_factor));
        assert_eq!(s.controller.model.inertia_factor[2], values[inertia_at]);
        assert_eq!(s.vehicle.mass_kg, scenario.vehicle.mass_kg);
    }
}
