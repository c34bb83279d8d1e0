//! Flight-log replay: a simulated run exported as a flight log and replayed through the same estimators gives the
//! live run's online estimates (every law, to 1e-9 — in fact bit for bit, since the log keeps every f64 exactly);
//! the shipped example log replays to its golden estimates; and every kind of bad log is refused by
//! `quadest replay` with a message naming the file, line and column, and exit code 2.

#![allow(clippy::unwrap_used, reason = "integration test: a panic is the failure report")]

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use quadest::flightlog::{self, FlightLog, ReadOptions};
use quadest::outcome::EstimatorRun;
use quadest::replay::{self, GravitySource};
use quadest::runner::{RunOptions, run};
use quadest::scenario::Scenario;

const QUADEST: &str = env!("CARGO_BIN_EXE_quadest");

/// Six laws (plus an accelerometer variant) on the same samples, datasheet sensors, non-default gravity (so the
/// log's `g_m_s2` column matters).
const ROUND_TRIP_YAML: &str = r#"
name: replay-round-trip
seed: 3
duration_s: 2.5
physics: {rate_hz: 1000, gravity_m_s2: 9.80665}
sensors: {preset: datasheet}
excitation:
  reference:
    - kind: lissajous
      centre_world_m: [0.0, 0.0, 1.0]
      amplitudes_m: [0.5, 0.3, 0.2]
      frequencies_hz: [0.5, 0.7, 0.4]
      ramp_s: 0.3
      yaw: {kind: oscillation, amplitude_rad: 0.3, period_s: 2.0}
estimators:
  - {name: adaptive, law: {kind: adaptive}}
  - {name: finite_time, law: {kind: finite_time}}
  - {name: rls, law: {kind: rls}}
  - {name: gradient, law: {kind: gradient}}
  - {name: drem, law: {kind: drem}}
  - {name: batch_ls, law: {kind: batch_ls}}
  - {name: rls_accel, law: {kind: rls}, translational: accelerometer}
"#;

const ALL_LAWS: [&str; 6] = ["adaptive", "finite_time", "rls", "gradient", "drem", "batch_ls"];

fn temp_dir(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("quadest-replay-{}-{test}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn close(a: f64, b: f64, relative: f64) -> bool {
    (a.is_nan() && b.is_nan()) || a == b || (a - b).abs() <= relative * a.abs().max(b.abs())
}

/// Asserts the replayed runs equal the live ones: same ticks, estimates within 1e-9 (relative, floor 1), same
/// excitation report. Returns the largest absolute estimate difference.
fn assert_same_runs(live: &[EstimatorRun], replayed: &[EstimatorRun]) -> f64 {
    assert_eq!(live.len(), replayed.len());
    let mut worst = 0.0_f64;
    for (l, r) in live.iter().zip(replayed) {
        assert_eq!((&l.name, &l.law, l.diverged), (&r.name, &r.law, r.diverged));
        assert_eq!(l.history.len(), r.history.len(), "{}: number of estimates", l.name);
        for (a, b) in l.history.iter().zip(&r.history) {
            assert_eq!(a.time_s, b.time_s, "{}", l.name);
            for i in 0..7 {
                let d = (a.estimate[i] - b.estimate[i]).abs();
                worst = worst.max(d);
                assert!(
                    d <= 1e-9 * a.estimate[i].abs().max(1.0),
                    "{} a{} at t = {} s: live {} replay {}",
                    l.name,
                    i + 1,
                    a.time_s,
                    a.estimate[i],
                    b.estimate[i]
                );
                assert_eq!(a.truth[i], b.truth[i]);
            }
        }
        for b in 0..4 {
            assert!(close(l.lambda_min[b], r.lambda_min[b], 1e-9), "{}: λmin {b}", l.name);
        }
        assert_eq!(l.first_excited_s, r.first_excited_s, "{}", l.name);
    }
    worst
}

#[test]
fn an_exported_log_replays_to_the_live_estimates_for_every_law() {
    let scenario = Scenario::from_yaml(ROUND_TRIP_YAML, "round-trip").unwrap();
    let live = run(&scenario, RunOptions { run_seed: scenario.seed, record: false, capture_log: true }).unwrap();
    assert!(live.log.len() > 400, "only {} samples fed", live.log.len());
    let laws: Vec<&str> = live.estimators.iter().map(|e| e.law.as_str()).collect();
    for law in ALL_LAWS {
        assert!(laws.contains(&law), "{law} not covered");
    }

    let names: Vec<String> = live.estimators.iter().map(|e| e.name.clone()).collect();
    let path = temp_dir("in-process").join("log.csv");
    flightlog::write_csv(&path, &FlightLog::from_run(&live.log, &names)).unwrap();
    let log = flightlog::read_csv(&path, &ReadOptions::default()).unwrap();
    assert!(log.warnings.is_empty(), "{:?}", log.warnings);
    assert_eq!(log.records.len(), live.log.len());
    assert!(log.columns.accel && log.columns.truth && log.columns.gravity && log.columns.position);
    assert_eq!(log.columns.estimators, names);
    // The samples read back are the samples fed, bit for bit.
    for (record, row) in log.records.iter().zip(&live.log) {
        assert_eq!(record.sample(f64::NAN), row.sample);
    }

    let gravity = replay::resolve_gravity(&log, None, None).unwrap();
    assert_eq!(gravity, GravitySource::LogColumn);
    let replayed = replay::replay(&log, &scenario.estimators, gravity.fallback_m_s2()).unwrap();
    let worst = assert_same_runs(&live.estimators, &replayed.estimators);
    println!("largest |live − replay| estimate difference over {} samples: {worst:e}", log.records.len());
    assert!(replayed.warnings.is_empty(), "{:?}", replayed.warnings);

    // The summary tables agree too, and the replay's trace can be recorded (every column has one entry per row).
    assert_eq!(
        quadest::summary::render_estimators(&live.estimators),
        quadest::summary::render_estimators(&replayed.estimators)
    );
    let rrd = temp_dir("in-process").join("replay.rrd");
    quadest::recording::write_rrd(&rrd, &replayed.trace, &quadest::trace::RecordingMeta::default()).unwrap();
}

fn quadest(args: &[&str]) -> Output {
    Command::new(QUADEST).args(args).output().unwrap()
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Columns of a CSV file by name.
fn csv_columns(path: &Path) -> HashMap<String, Vec<f64>> {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let header: Vec<String> = reader.headers().unwrap().iter().map(str::to_owned).collect();
    let mut columns: HashMap<String, Vec<f64>> = header.iter().map(|h| (h.clone(), Vec::new())).collect();
    for record in reader.records() {
        let record = record.unwrap();
        for (name, cell) in header.iter().zip(record.iter()) {
            columns.get_mut(name).unwrap().push(cell.parse().unwrap());
        }
    }
    columns
}

#[test]
fn run_log_csv_then_replay_through_the_binary_gives_the_live_estimates() {
    let dir = temp_dir("binary");
    let scenario = dir.join("round-trip.yaml");
    std::fs::write(&scenario, ROUND_TRIP_YAML).unwrap();
    let log = dir.join("log.csv");
    let estimates = dir.join("estimates.csv");

    let out = quadest(&["run", scenario.to_str().unwrap(), "--no-record", "--log-csv", log.to_str().unwrap()]);
    let run_stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "run: {run_stdout}{}", text(&out.stderr));
    assert!(run_stdout.contains("flight log: "), "{run_stdout}");

    let out = quadest(&[
        "replay",
        log.to_str().unwrap(),
        "--scenario",
        scenario.to_str().unwrap(),
        "--no-record",
        "--out-csv",
        estimates.to_str().unwrap(),
    ]);
    let replay_stdout = text(&out.stdout);
    assert_eq!(out.status.code(), Some(0), "replay: {replay_stdout}{}", text(&out.stderr));
    assert!(replay_stdout.contains("gravity from the log's g_m_s2 column"), "{replay_stdout}");

    // The estimator table and excitation lines printed by `run` reappear verbatim in `replay`.
    let lines: Vec<&str> = run_stdout.lines().collect();
    let first = lines.iter().position(|l| l.starts_with("estimator ")).unwrap();
    let last = lines.iter().rposition(|l| l.starts_with("excitation ")).unwrap();
    let block = lines[first..=last].join("\n");
    assert!(replay_stdout.contains(&block), "run printed\n{block}\nreplay printed\n{replay_stdout}");

    // The estimates after every sample equal the live ones logged by `run` (the log's est_* columns).
    let logged = csv_columns(&log);
    let replayed = csv_columns(&estimates);
    assert_eq!(logged["t_s"], replayed["t_s"]);
    let mut compared = 0;
    for (name, values) in &replayed {
        if name.starts_with("est_") || name.starts_with("truth_") {
            for (a, b) in logged[name].iter().zip(values) {
                assert!(close(*a, *b, 1e-9), "{name}: logged {a} replayed {b}");
            }
            compared += 1;
        }
    }
    assert_eq!(compared, 7 * 8, "7 truth and 7 × 7 estimate columns");
}

fn example(file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("examples/flight-logs").join(file)
}

/// The shipped example log replays to its stored estimates.
///
/// To regenerate the log and the golden file (after an intentional change; review the diff):
/// `examples/flight-logs/regenerate.sh` (see docs/flight-log-format.md; after an estimator-only change just its
/// second command, `cargo run -- replay … --out-csv examples/flight-logs/paper-200hz.expected.csv`).
#[test]
fn the_example_log_replays_to_its_golden_estimates() {
    let log = flightlog::read_csv(&example("paper-200hz.csv"), &ReadOptions::default()).unwrap();
    assert!(log.warnings.is_empty(), "{:?}", log.warnings);
    assert_eq!(log.records.len(), 977, "the paper's experiment has 977 samples");
    let dt = replay::median_interval_s(&log);
    assert!((dt - 0.005).abs() < 1e-9, "median interval {dt} s");
    let file = replay::load_estimators(&example("paper-200hz.scenario.yaml")).unwrap();
    let laws: std::collections::HashSet<&str> = file.estimators.iter().map(|e| e.law.name()).collect();
    assert_eq!(laws.len(), 6, "every law: {laws:?}");
    let gravity = replay::resolve_gravity(&log, None, file.gravity_m_s2).unwrap();
    let result = replay::replay(&log, &file.estimators, gravity.fallback_m_s2()).unwrap();

    let out = temp_dir("golden").join("estimates.csv");
    replay::write_estimates_csv(&out, &result).unwrap();
    let got = csv_columns(&out);
    let expected = csv_columns(&example("paper-200hz.expected.csv"));
    let mut names: Vec<&String> = expected.keys().collect();
    names.sort();
    let got_names = {
        let mut n: Vec<&String> = got.keys().collect();
        n.sort();
        n
    };
    assert_eq!(got_names, names, "columns");
    for name in names {
        assert_eq!(got[name].len(), expected[name].len(), "{name}");
        for (row, (a, b)) in got[name].iter().zip(&expected[name]).enumerate() {
            assert!(close(*a, *b, 1e-9), "{name}, data row {}: replay {a}, golden {b}", row + 1);
        }
    }
}

// ---- Bad logs through the binary ----

/// A plausible synthetic log of `rows` rows (5 ms apart); `edit(row, cells)` may change a row's cells (in
/// `REQUIRED_COLUMNS` order).
fn synthetic_log(rows: usize, edit: impl Fn(usize, &mut Vec<String>)) -> String {
    let mut text = flightlog::REQUIRED_COLUMNS.join(",") + "\n";
    for i in 0..rows {
        let t = i as f64 * 0.005;
        let s = |f: f64| (f * t).sin();
        let (half_yaw, half_roll) = (0.1 * s(1.3), 0.05 * s(2.1));
        let q = nalgebra::UnitQuaternion::from_euler_angles(2.0 * half_roll, 0.0, 2.0 * half_yaw);
        let q = q.quaternion();
        let mut cells: Vec<String> = [
            t,
            2.45 + 0.2 * s(3.0),
            0.02 * s(5.0),
            0.02 * s(4.0),
            0.001 * s(6.0),
            0.3 * s(2.0),
            0.2 * s(2.5),
            0.1 * s(1.5),
            q.w,
            q.i,
            q.j,
            q.k,
            0.3 * s(0.5),
            0.2 * s(0.7),
            0.1 * s(0.9),
        ]
        .iter()
        .map(|v| v.to_string())
        .collect();
        edit(i, &mut cells);
        text += &cells.join(",");
        text += "\n";
    }
    text
}

const ESTIMATORS_ONLY_YAML: &str =
    "estimators:\n  - {name: adaptive, law: {kind: adaptive}}\n  - {name: rls, law: {kind: rls}}\n";

/// Runs `quadest replay` on a log with contents `log_text`, with an estimators-only file.
fn replay_text(test: &str, log_text: &str) -> (Option<i32>, String, String, PathBuf) {
    let dir = temp_dir(test);
    let log = dir.join(format!("{test}.csv"));
    std::fs::write(&log, log_text).unwrap();
    let estimators = dir.join("estimators.yaml");
    std::fs::write(&estimators, ESTIMATORS_ONLY_YAML).unwrap();
    let out = quadest(&["replay", log.to_str().unwrap(), "--scenario", estimators.to_str().unwrap(), "--no-record"]);
    (out.status.code(), text(&out.stdout), text(&out.stderr), log)
}

/// Asserts exit 2 and a message naming the file and every one of `needles`.
fn assert_refused(test: &str, log_text: &str, needles: &[&str]) {
    let (code, _, stderr, log) = replay_text(test, log_text);
    assert_eq!(code, Some(2), "{test}: exit {code:?}, stderr:\n{stderr}");
    assert!(stderr.contains(&log.display().to_string()), "{test}: file not named in:\n{stderr}");
    for needle in needles {
        assert!(stderr.contains(needle), "{test}: {needle:?} missing from:\n{stderr}");
    }
}

#[test]
fn a_good_synthetic_log_with_an_estimators_only_file_replays() {
    let (code, stdout, stderr, _) = replay_text("good", &synthetic_log(200, |_, _| ()));
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    assert!(stdout.contains("200 samples"), "{stdout}");
    assert!(stdout.contains("truth not in the log"), "{stdout}");
    assert!(stdout.contains("gravity 9.81 m/s² (default)"), "{stdout}");
    assert!(stdout.lines().any(|l| l.starts_with("adaptive") && l.contains("n/a")), "{stdout}");
    assert!(stderr.is_empty(), "{stderr}");
}

#[test]
fn missing_required_column() {
    let text = synthetic_log(50, |_, cells| {
        cells.remove(7);
    })
    .replace("gyro_z_rad_s,", "");
    assert_refused("missing-column", &text, &["line 1: missing required column `gyro_z_rad_s`"]);
}

#[test]
fn non_monotonic_time() {
    let text = synthetic_log(50, |i, cells| {
        if i == 30 {
            cells[0] = "0.1".into(); // rows 0…29 run from 0 to 0.145 s
        }
    });
    assert_refused(
        "non-monotonic",
        &text,
        &["line 32 (data row 31), column `t_s`: time 0.1 s is not after 0.14", "on line 31", "strictly increasing"],
    );
}

#[test]
fn nan_and_empty_cells_past_the_threshold() {
    // 5 bad rows of 200 is 2.5 %, above the 1 % tolerated.
    let text = synthetic_log(200, |i, cells| match i {
        3 | 50 => cells[5] = "NaN".into(),
        70 | 71 | 150 => cells[13] = String::new(),
        _ => {}
    });
    assert_refused(
        "nan-past-threshold",
        &text,
        &["5 of 200 data rows have NaN or empty measurement cells", "first: line 5, column `gyro_x_rad_s`", "1 %"],
    );
}

#[test]
fn nan_and_empty_cells_below_the_threshold_warn_and_proceed() {
    let text = synthetic_log(200, |i, cells| match i {
        10 => cells[5] = "nan".into(),
        120 => cells[1] = String::new(),
        _ => {}
    });
    let (code, stdout, stderr, _) = replay_text("nan-below-threshold", &text);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    assert!(stderr.contains("warning: "), "{stderr}");
    assert!(
        stderr.contains("skipped 2 of 200 data rows with NaN or empty measurement cells (lines 12, 122)"),
        "{stderr}"
    );
    assert!(stdout.contains("198 samples"), "{stdout}");
    assert!(stdout.contains("2 rows skipped"), "{stdout}");
}

#[test]
fn wrong_unit_suffix() {
    for (found, expected, suffix) in [
        ("u1", "u1_n", "suffix `_n`: newtons"),
        ("gyro_x_deg_s", "gyro_x_rad_s", "suffix `_rad_s`: rad/s"),
        ("vel_z_mm_s", "vel_z_m_s", "suffix `_m_s`: m/s"),
    ] {
        let text = synthetic_log(20, |_, _| ()).replacen(expected, found, 1);
        assert_refused(
            &format!("wrong-units-{found}"),
            &text,
            &[&format!("`{found}` has the wrong unit suffix: expected `{expected}`"), suffix],
        );
    }
}

#[test]
fn missing_file() {
    let dir = temp_dir("missing-file");
    let estimators = dir.join("estimators.yaml");
    std::fs::write(&estimators, ESTIMATORS_ONLY_YAML).unwrap();
    let log = dir.join("no-such-log.csv");
    let out = quadest(&["replay", log.to_str().unwrap(), "--scenario", estimators.to_str().unwrap(), "--no-record"]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("no-such-log.csv: cannot read the flight log"), "{stderr}");
}

#[test]
fn unknown_columns_warn_and_gravity_conflicts_are_refused() {
    let log_text = synthetic_log(20, |_, cells| cells.push("11.1".into()));
    let log_text = log_text.replacen("vel_z_m_s\n", "vel_z_m_s,battery_v\n", 1);
    let (code, _, stderr, _) = replay_text("unknown-column", &log_text);
    assert_eq!(code, Some(0), "{stderr}");
    assert!(stderr.contains("column 16 `battery_v` is not part of the flight-log format and is ignored"), "{stderr}");

    let log_text = synthetic_log(20, |_, cells| cells.push("9.81".into()));
    let log_text = log_text.replacen("vel_z_m_s\n", "vel_z_m_s,g_m_s2\n", 1);
    let dir = temp_dir("gravity-conflict");
    let log = dir.join("g.csv");
    std::fs::write(&log, log_text).unwrap();
    let estimators = dir.join("estimators.yaml");
    std::fs::write(&estimators, ESTIMATORS_ONLY_YAML).unwrap();
    let args = ["replay", log.to_str().unwrap(), "--scenario", estimators.to_str().unwrap(), "--no-record"];
    let out = quadest(&[&args[..], &["--gravity-m-s2", "9.8"]].concat());
    assert_eq!(out.status.code(), Some(2));
    assert!(text(&out.stderr).contains("differs from the --gravity-m-s2 9.8 m/s²"), "{}", text(&out.stderr));
    assert_eq!(quadest(&[&args[..], &["--gravity-m-s2", "9.81"]].concat()).status.code(), Some(0));
}

#[test]
fn a_scenario_without_estimators_is_refused_for_replay() {
    let dir = temp_dir("no-estimators");
    let log = dir.join("log.csv");
    std::fs::write(&log, synthetic_log(10, |_, _| ())).unwrap();
    let scenario = dir.join("s.yaml");
    std::fs::write(&scenario, "name: x\nduration_s: 1\n").unwrap();
    let out = quadest(&["replay", log.to_str().unwrap(), "--scenario", scenario.to_str().unwrap(), "--no-record"]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("s.yaml") && stderr.contains("missing field `estimators`"), "{stderr}");
}

#[test]
fn log_csv_needs_estimators_sharing_their_samples() {
    let dir = temp_dir("log-needs-common");
    let scenario = dir.join("s.yaml");
    std::fs::write(
        &scenario,
        "name: x\nduration_s: 0.2\nestimators:\n  - {name: a, law: {kind: adaptive}}\n  - {name: b, law: {kind: rls}, \
         rate_hz: 100}\n",
    )
    .unwrap();
    let log = dir.join("log.csv");
    let out = quadest(&["run", scenario.to_str().unwrap(), "--no-record", "--log-csv", log.to_str().unwrap()]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains("--log-csv") && stderr.contains("share rate_hz"), "{stderr}");
    assert!(!log.exists());
}

// ---- Real flight logs in: importers (src/import), vehicle files, rotational-only replay ----

fn fixture(file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/crazyflie-sysid").join(file)
}

/// The shipped real Crazyflie flight imports (rotational-only: gyro, accelerometer, PWM) and replays; the verdicts
/// are the ones docs/real-flights.md reports. Tolerances: the counts are exact; the estimates are only bounded,
/// because what they show is the known bias of the paper's model on a real flight (a2, a4 several times below
/// l/J from the published inertia), which the optional trim/damping/band-limited terms are meant to remove.
#[test]
fn the_real_crazyflie_flight_imports_and_replays_rotational_blocks_only() {
    let dir = temp_dir("real-crazyflie");
    let out = dir.join("flight.csv");
    let o = quadest(&[
        "import",
        "crazyflie",
        fixture("log15-72s-86s.usd").to_str().unwrap(),
        "--vehicle",
        fixture("vehicle.yaml").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    let stdout = text(&o.stdout);
    assert!(stdout.contains("14121 samples on the gyro clock") && stdout.contains("rotational-only"), "{stdout}");

    let log = flightlog::read_csv(&out, &ReadOptions::default()).unwrap();
    assert!(log.columns.rotational_only && log.columns.accel);
    assert_eq!(log.records.len(), 14121);
    // Hover check of the rotor model: mean U1 over the flight within 25 % of m·g for 27 g (the mass without the
    // uSD deck; the flight climbs and descends, so only the order is checked).
    let mean_u1 = log.records.iter().map(|r| r.inputs.u1_n).sum::<f64>() / log.records.len() as f64;
    assert!((mean_u1 / (0.027 * 9.81) - 1.0).abs() < 0.25, "mean U1 {mean_u1} N");

    let file = replay::load_estimators(&fixture("estimators.yaml")).unwrap();
    let result = replay::replay(&log, &file.estimators, 9.81).unwrap();
    assert!(
        result.warnings.iter().any(|w| w.contains("translational block {a1} was skipped")),
        "{:?}",
        result.warnings
    );
    let vehicle = quadest::vehicle_file::VehicleFile::from_file(&fixture("vehicle.yaml")).unwrap();
    let (known, _) = vehicle.known_parameters().unwrap();
    for run in &result.estimators {
        assert!(!run.diverged, "{} diverged", run.name);
        let last = run.history.last().unwrap().estimate;
        assert_eq!(last[0], 0.0, "{}: a1 must stay at its initial estimate", run.name);
        // {a1} is never excited, and yaw drag torque alone does not excite {a6,a7}. Roll and pitch carry signal
        // (λmin of the paper's check crosses its threshold), but the paper's model without the motor lag leaves a
        // residual so large that the data do not pin a2…a5 down: the scale-free verdict says "not excited", in
        // agreement with estimates several times below l/J (docs/real-flights.md).
        for b in 0..4 {
            assert_eq!(run.first_excited_s[b], None, "{} block {b}", run.name);
        }
        if run.name != "paper" {
            for i in [1, 3] {
                assert!(
                    last[i] > 0.0 && last[i] < known[i],
                    "{} a{}: {} vs l/J {}",
                    run.name,
                    i + 1,
                    last[i],
                    known[i]
                );
            }
        }
    }
}

/// A simulated flight exported as a foreign CSV — NED/FRD frames, deg/s, g, milliseconds, scalar-last quaternions,
/// rotor speeds in rpm from an inverse mixer — and imported back with a mapping file equals the original. The
/// export is written here from rotation matrices, independently of the importer's quaternion algebra.
/// Tolerance 1e-9 relative (floor 1e-12): unit factors and the 4×4 mixer round trip cost a few ulps.
#[test]
fn a_flight_exported_in_ned_frd_and_deg_s_imports_back_to_the_original() {
    use nalgebra::{Matrix3, Rotation3, UnitQuaternion};
    let original = flightlog::read_csv(&example("paper-200hz.csv"), &ReadOptions::default()).unwrap();
    let dir = temp_dir("round-trip-mapped");
    let vehicle_yaml = "name: sim-x\narm_length_m: 0.25\nrotors:\n  - {position_body_m: [0.25, -0.25, 0], spin: ccw}\n  - {position_body_m: [-0.25, -0.25, 0], spin: cw}\n  - {position_body_m: [-0.25, 0.25, 0], spin: ccw}\n  - {position_body_m: [0.25, 0.25, 0], spin: cw}\nrotor_model: {kind: rotor_speed, thrust_coefficient_n_per_rad2_s2: 1.0e-5, torque_coefficient_nm_per_rad2_s2: 1.0e-7}\n";
    let vehicle = quadest::vehicle_file::VehicleFile::from_yaml(vehicle_yaml, "sim-x").unwrap();
    std::fs::write(dir.join("vehicle.yaml"), vehicle_yaml).unwrap();
    let enu_to_ned = Matrix3::new(0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0);
    let flu_to_frd = Matrix3::from_diagonal(&nalgebra::Vector3::new(1.0, -1.0, -1.0));
    let f = flightlog::format_f64;
    let mut csv = String::from("time_ms,gx,gy,gz,qx,qy,qz,qw,vn,ve,vd,ax,ay,az,m1,m2,m3,m4\n");
    let mut kept = Vec::new();
    for r in &original.records {
        let Some(rpm) = quadest::import::mapped_csv::rotor_speeds_for(&vehicle, &r.inputs) else { continue };
        kept.push(r.clone());
        let g = flu_to_frd * r.body_rates_rad_s * (180.0 / std::f64::consts::PI);
        let rot = enu_to_ned * r.world_from_body.to_rotation_matrix().into_inner() * flu_to_frd;
        let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(rot));
        let v = enu_to_ned * r.velocity_world_m_s;
        let a = flu_to_frd * r.specific_force_body_m_s2.unwrap() / 9.80665;
        let cells: Vec<String> = [r.time_s * 1000.0, g.x, g.y, g.z, q.i, q.j, q.k, q.w, v.x, v.y, v.z, a.x, a.y, a.z]
            .into_iter()
            .chain(rpm.iter().map(|w| w * 60.0 / (2.0 * std::f64::consts::PI)))
            .map(f)
            .collect();
        csv += &(cells.join(",") + "\n");
    }
    assert!(
        kept.len() * 100 >= original.records.len() * 95,
        "{} of {} rows exportable",
        kept.len(),
        original.records.len()
    );
    std::fs::write(dir.join("flight.csv"), csv).unwrap();
    std::fs::write(
        dir.join("mapping.yaml"),
        "time: {column: time_ms, unit: ms}\nframes: {body: frd, world: ned}\ngyro: {columns: [gx, gy, gz], unit: deg_s}\n\
         attitude: {columns: [qx, qy, qz, qw], order: xyzw}\nvelocity: {columns: [vn, ve, vd], unit: m_s}\n\
         accel: {columns: [ax, ay, az], unit: g}\nmotors: {columns: [m1, m2, m3, m4], unit: rpm}\n",
    )
    .unwrap();
    let imported =
        quadest::import::mapped_csv::import(&dir.join("flight.csv"), &dir.join("mapping.yaml"), &vehicle).unwrap();
    let back = &imported.log.records;
    assert_eq!(back.len(), kept.len());
    assert!(!imported.log.columns.rotational_only && imported.log.columns.accel);
    let near = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1e-3);
    for (b, o) in back.iter().zip(&kept) {
        assert!(near(b.time_s, o.time_s), "{} vs {}", b.time_s, o.time_s);
        for k in 0..3 {
            assert!(near(b.body_rates_rad_s[k], o.body_rates_rad_s[k]), "t {}: gyro {k}", o.time_s);
            assert!(near(b.velocity_world_m_s[k], o.velocity_world_m_s[k]), "t {}: velocity {k}", o.time_s);
            let (ba, oa) = (b.specific_force_body_m_s2.unwrap(), o.specific_force_body_m_s2.unwrap());
            assert!(near(ba[k], oa[k]), "t {}: accel {k}", o.time_s);
        }
        assert!(b.world_from_body.angle_to(&o.world_from_body) < 1e-9, "t {}", o.time_s);
        let (bu, ou) = (b.inputs, o.inputs);
        for (x, y) in [(bu.u1_n, ou.u1_n), (bu.u2_n, ou.u2_n), (bu.u3_n, ou.u3_n), (bu.u4_n_m, ou.u4_n_m)] {
            assert!((x - y).abs() <= 1e-9 * ou.u1_n, "t {}: {x} vs {y}", o.time_s);
        }
    }
}

fn import_refused(test: &str, format: &str, log_bytes: &[u8], extra: &[&str], needles: &[&str]) {
    let dir = temp_dir(test);
    let log = dir.join("log.bin");
    std::fs::write(&log, log_bytes).unwrap();
    let out = dir.join("out.csv");
    let vehicle = fixture("vehicle.yaml");
    let mut args = vec!["import", format, log.to_str().unwrap(), "--vehicle", vehicle.to_str().unwrap()];
    args.extend_from_slice(extra);
    args.extend_from_slice(&["--out", out.to_str().unwrap()]);
    let o = quadest(&args);
    let stderr = text(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    // The message names the file at fault: the log, or the mapping file given in `extra`.
    let named = std::iter::once(log.to_str().unwrap()).chain(extra.iter().copied());
    assert!(named.into_iter().any(|p| stderr.contains(&format!("{p}:"))), "the message names the file: {stderr}");
    for needle in needles {
        assert!(stderr.contains(needle), "expected {needle:?} in: {stderr}");
    }
    assert!(!out.exists(), "nothing is written for a refused import");
}

#[test]
fn truncated_and_corrupt_crazyflie_logs_are_refused_with_the_byte_offset() {
    let bytes = std::fs::read(fixture("log15-72s-86s.usd")).unwrap();
    // Cut mid-record: the CRC no longer matches (the last 4 bytes are record data now).
    import_refused("usd-truncated", "crazyflie", &bytes[..bytes.len() - 1000], &[], &["byte ", "truncated"]);
    let mut flipped = bytes.clone();
    flipped[300_000] ^= 0x10;
    import_refused(
        "usd-corrupt",
        "crazyflie",
        &flipped,
        &[],
        &["CRC-32 mismatch", &format!("byte {}", bytes.len() - 4)],
    );
    import_refused("usd-header", "crazyflie", &bytes[..60], &[], &["byte ", "the file ends inside"]);
    let gyro_only = quadest::import::crazyflie::encode_usd(
        "fixedFrequency",
        &["gyro.x", "gyro.y", "gyro.z"],
        &[(1000, vec![0.0, 0.0, 0.0]), (2000, vec![0.0, 0.0, 0.0])],
    );
    import_refused("usd-missing", "crazyflie", &gyro_only, &[], &["missing variables motor.m1", "gyro.x"]);
}

#[test]
fn a_corrupt_ulog_is_refused() {
    import_refused("ulog-garbage", "px4", b"this is not a ULog file at all, just text\n", &[], &["ULog"]);
    import_refused("ulog-empty", "px4", b"", &[], &["ULog"]);
}

#[test]
fn mapped_csv_with_unknown_units_or_missing_columns_is_refused() {
    let dir = temp_dir("mapping-bad");
    let mapping = dir.join("mapping.yaml");
    let good = "time: {column: t, unit: s}\nframes: {body: flu, world: enu}\ngyro: {columns: [gx, gy, gz], unit: rad_s}\n\
                motors: {columns: [m1, m2, m3, m4], unit: command}\n";
    let csv = b"t,gx,gy,gz,m1,m2,m3,m4\n0,0,0,0,30000,30000,30000,30000\n0.001,0,0,0,30000,30000,30000,30000\n";
    std::fs::write(&mapping, good.replace("unit: rad_s", "unit: furlongs")).unwrap();
    let m = mapping.to_str().unwrap();
    import_refused("mapping-unit", "csv", csv, &["--mapping", m], &["line 3", "furlongs", "deg_s"]);
    std::fs::write(&mapping, good.replace("world: enu", "world: nwu")).unwrap();
    import_refused("mapping-frame", "csv", csv, &["--mapping", m], &["line 2", "nwu"]);
    std::fs::write(&mapping, good.replace("[gx, gy, gz]", "[gx, gy, gyro_z]")).unwrap();
    import_refused("mapping-column", "csv", csv, &["--mapping", m], &["missing column `gyro_z`"]);
    std::fs::write(&mapping, good).unwrap();
    let bad_cell = b"t,gx,gy,gz,m1,m2,m3,m4\n0,0,0,0,30000,30000,30000,30000\n0.001,0,abc,0,30000,30000,30000,30000\n";
    import_refused("mapping-cell", "csv", bad_cell, &["--mapping", m], &["line 3, column `gy`", "\"abc\""]);
    // The good mapping imports (rotational-only: no attitude, no velocity).
    let dir = temp_dir("mapping-good");
    std::fs::write(dir.join("log.csv"), csv).unwrap();
    let out = dir.join("out.csv");
    let o = quadest(&[
        "import",
        "csv",
        dir.join("log.csv").to_str().unwrap(),
        "--mapping",
        m,
        "--vehicle",
        fixture("vehicle.yaml").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o.stderr));
    assert!(flightlog::read_csv(&out, &ReadOptions::default()).unwrap().columns.rotational_only);
}

#[test]
fn the_shipped_vehicle_schema_is_up_to_date() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("docs/vehicle.schema.json");
    let shipped = std::fs::read_to_string(&path).unwrap();
    let generated = serde_json::to_string_pretty(&quadest::vehicle_file::VehicleFile::json_schema()).unwrap();
    assert!(
        shipped.trim_end() == generated,
        "docs/vehicle.schema.json is stale: regenerate with `cargo run -- import vehicle-schema > docs/vehicle.schema.json`"
    );
}

/// Issue 15: a `g_m_s2` column of −9.81 is refused as `--gravity-m-s2 -9.81` is.
#[test]
fn issue_15_a_negative_gravity_column_is_refused() {
    let log_text = synthetic_log(20, |_, cells| cells.push("-9.81".into()));
    let log_text = log_text.replacen("vel_z_m_s\n", "vel_z_m_s,g_m_s2\n", 1);
    assert_refused("negative-gravity", &log_text, &["g_m_s2 = -9.81", "must be > 0"]);
}

/// Issue 15: inputs of 1e308 N make λmin infinite; the replay marks the estimators and does not exit 0.
#[test]
fn issue_15_absurd_inputs_are_marked_unsound_and_do_not_pass() {
    let (code, stdout, stderr, _) = replay_text("absurd-u1", &synthetic_log(200, |_, cells| cells[1] = "1e308".into()));
    assert_eq!(code, Some(1), "{stdout}{stderr}");
    assert!(stdout.lines().any(|l| l.starts_with("UNSOUND estimator adaptive")), "{stdout}");
    assert!(stdout.lines().any(|l| l.starts_with("UNSOUND estimator rls")), "{stdout}");
}

/// Issue 15: a log larger than the reader's bound is refused before it is read (a sparse file: no disk is used).
#[test]
fn issue_15_a_huge_log_is_refused_before_reading() {
    let dir = temp_dir("huge-log");
    let log = dir.join("huge.csv");
    let file = std::fs::File::create(&log).unwrap();
    file.set_len(flightlog::MAX_LOG_BYTES + 1).unwrap();
    let estimators = dir.join("estimators.yaml");
    std::fs::write(&estimators, ESTIMATORS_ONLY_YAML).unwrap();
    let out = quadest(&["replay", log.to_str().unwrap(), "--scenario", estimators.to_str().unwrap(), "--no-record"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("at most 1073741824 are read"), "{}", text(&out.stderr));
    std::fs::remove_file(&log).unwrap();
}
