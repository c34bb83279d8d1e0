//! What a flight keeps for later: the trace (one row per recording period, when recording) and the flight log
//! (every sample fed, when capturing one).

use super::RunOptions;
use crate::outcome::LogRow;
use crate::trace::{EstimatorSample, Trace, TraceRow};

/// A flight's trace and flight log as they grow.
pub(super) struct Recorder {
    /// Physics steps per trace row; `None` when not recording.
    every_steps: Option<u64>,
    capture_log: bool,
    trace: Trace,
    log: Vec<LogRow>,
}

impl Recorder {
    /// A recorder for `options`, a row every `every_steps` physics steps, `trace` empty with its estimator columns.
    pub(super) fn new(options: &RunOptions, every_steps: u64, trace: Trace) -> Self {
        Self {
            every_steps: options.record.then_some(every_steps),
            capture_log: options.capture_log,
            trace: if options.record { trace } else { Trace::default() },
            log: Vec::new(),
        }
    }

    /// True when the physics step number `steps_done` ends a recording period.
    pub(super) fn row_due(&self, steps_done: u64) -> bool {
        self.every_steps.is_some_and(|every| steps_done.is_multiple_of(every))
    }

    /// Appends one trace row: the vehicle's signals and each estimator's values.
    pub(super) fn push_row(&mut self, row: &TraceRow, estimators: impl IntoIterator<Item = EstimatorSample>) {
        self.trace.push(row, estimators);
    }

    /// True when a flight log is being captured.
    pub(super) fn captures_log(&self) -> bool {
        self.capture_log
    }

    /// Appends one flight-log row.
    pub(super) fn push_log(&mut self, row: LogRow) {
        self.log.push(row);
    }

    /// The trace so far.
    pub(super) fn trace(&self) -> &Trace {
        &self.trace
    }

    /// The trace and the flight log.
    pub(super) fn into_parts(self) -> (Trace, Vec<LogRow>) {
        (self.trace, self.log)
    }
}
