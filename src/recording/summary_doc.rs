//! The run's summary as a markdown document for the recording's `summary` entity: the flight line, two tables
//! with one row per law (its line's colour in the plots, the final |error| of a1…a7 in %, the time from which it
//! stays within 5 %) and the verdict
//! of every expectation, failures first — the numbers `quadest run` prints, in the viewer beside the plots.

use std::fmt::Write as _;

use quadest_estimator::PARAMETER_COUNT;

use super::paths;
use crate::trace::Trace;

/// The summary of a flown run (from [`crate::summary`]'s rows and verdicts, the same numbers as `quadest run`).
pub fn run_markdown(
    scenario: &crate::scenario::Scenario,
    result: &crate::outcome::RunResult,
    verdicts: &[crate::summary::Verdict],
) -> String {
    let mut out = String::new();
    let passed = verdicts.iter().filter(|v| v.passed).count();
    let _ = writeln!(
        out,
        "## {} (seed {}): {}, {passed} of {} expectations hold\n",
        scenario.name,
        scenario.seed,
        result.outcome,
        verdicts.len()
    );
    let s = &result.stats;
    let _ = writeln!(
        out,
        "{:.2} s flown; RMS tracking error {:.1} mm (max {:.1} mm); peak speed {:.2} m/s; mixer saturated {:.3} s.\n",
        s.duration_s,
        s.rms_tracking_error_m * 1e3,
        s.max_tracking_error_m * 1e3,
        s.peak_speed_m_s,
        s.saturation_s
    );
    let rows = crate::summary::rows(result);
    let names: Vec<&str> = result.estimators.iter().map(|e| e.name.as_str()).collect();
    let row = |name: &str, param: &str| rows.iter().find(|r| r.estimator == name && r.param == param);
    let error =
        |name: &str, param: &str| row(name, param).map_or_else(|| "–".to_owned(), |r| percent(r.error_fraction));
    table(&mut out, "Final |error| [%]", &names, error);
    let t5 = |name: &str, param: &str| {
        row(name, param).map_or_else(
            || "–".to_owned(),
            |r| r.t_5_percent_s.map_or_else(|| "never".to_owned(), |t| format!("{t:.2}")),
        )
    };
    let _ = writeln!(out);
    table(&mut out, "Time from which |error| stays within 5 % [s]", &names, t5);
    if !verdicts.is_empty() {
        let _ = writeln!(out, "\n### Expectations\n");
        // Failures first: they are what a reader opens the recording for.
        for v in verdicts.iter().filter(|v| !v.passed).chain(verdicts.iter().filter(|v| v.passed)) {
            let _ = writeln!(out, "- {} {}", if v.passed { "PASS" } else { "**FAIL**" }, v.message);
        }
    }
    out
}

/// The summary a trace alone gives (a recording written from a trace, e.g. a replay): the final |error| of each
/// estimate against the recorded truth, at the last sample where both are finite.
pub(super) fn trace_markdown(trace: &Trace, scenario_name: &str, outcome: &str) -> String {
    let mut out = String::new();
    let end_s = trace.time_s.last().copied().unwrap_or(0.0);
    let _ = writeln!(out, "## {scenario_name}: {outcome}, {end_s:.2} s recorded\n");
    let names: Vec<&str> = trace.estimators.iter().map(|e| e.name.as_str()).collect();
    let cell = |name: &str, param: &str| {
        let estimator = trace.estimators.iter().find(|e| e.name == name);
        let index = (0..PARAMETER_COUNT).find(|&i| paths::param_name(i) == param);
        let (Some(estimator), Some(i)) = (estimator, index) else { return "–".to_owned() };
        estimator
            .estimates
            .iter()
            .zip(&trace.truth_params)
            .rev()
            .map(|(x, t)| crate::metric::error_fraction(i, x[i], t[i]))
            .find(|e| e.is_finite())
            .map_or_else(|| "n/a".to_owned(), percent)
    };
    table(&mut out, "Final |error| at the last recorded sample [%]", &names, cell);
    out
}

/// A fraction as a percentage, unit left to the table's title, with three significant digits at most (`0.0123`,
/// `1.23`, `123`).
fn percent(fraction: f64) -> String {
    let p = 100.0 * fraction;
    if !p.is_finite() {
        return "n/a".to_owned();
    }
    let decimals = if p >= 100.0 {
        0
    } else if p >= 10.0 {
        1
    } else if p >= 1.0 {
        2
    } else {
        // Three significant digits below 1 %, but at least 0.0001 % resolution.
        (2 - p.abs().log10().floor() as i32).clamp(2, 4) as usize
    };
    format!("{p:.decimals$}")
}

/// A markdown table: one row per law, one column per parameter.
fn table(out: &mut String, title: &str, names: &[&str], cell: impl Fn(&str, &str) -> String) {
    if names.is_empty() {
        let _ = writeln!(out, "No estimators.");
        return;
    }
    let params: Vec<String> = (0..PARAMETER_COUNT).map(paths::param_name).collect();
    let _ = writeln!(out, "### {title}\n");
    let _ = writeln!(out, "| law | line | {} |", params.join(" | "));
    let _ = writeln!(out, "|---|---|{}", "---:|".repeat(PARAMETER_COUNT));
    // The plots style the laws in trace order, as `names` lists them.
    for (e, name) in names.iter().enumerate() {
        let cells: Vec<String> = params.iter().map(|p| cell(name, p)).collect();
        let _ = writeln!(out, "| {name} | {} | {} |", super::law_style(e).name, cells.join(" | "));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percentages_keep_three_significant_digits() {
        assert_eq!(percent(0.5), "50.0");
        assert_eq!(percent(0.0123), "1.23");
        assert_eq!(percent(0.000_123), "0.0123");
        assert_eq!(percent(2.0), "200");
        assert_eq!(percent(f64::NAN), "n/a");
    }
}
