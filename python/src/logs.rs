//! The FMUs' log lines of a run, handed to Python's `logging` (the logger `fsic_cosim`)
//! rather than printed on stderr.
//!
//! A run releases the GIL, and an FMU logs from inside its calls on the run's thread: taking
//! the GIL there could stall the run behind any Python thread, or deadlock against one that
//! waits for the run. So the log callback only appends the line to a [`LogBuffer`] (bounded:
//! a chatty FMU cannot grow it without limit), and the call that ran the system hands the
//! lines to `logging` once it holds the GIL again, before it returns or raises.

use std::sync::{Arc, Mutex};

use cosim::runtime::LogHandler;
use fmi_import::{LogLine, Status};
use pyo3::prelude::*;

/// The most lines one call keeps; later ones are counted and reported in one line.
const MAX_LINES: usize = 10_000;

/// The name of the logger the lines go to.
pub const LOGGER: &str = "fsic_cosim";

#[derive(Default)]
struct Kept {
    lines: Vec<LogLine>,
    dropped: u64,
}

/// The log lines of one call, kept until [`LogBuffer::emit`].
#[derive(Clone, Default)]
pub struct LogBuffer(Arc<Mutex<Kept>>);

impl LogBuffer {
    /// The handler for [`cosim::runtime::RunOptions::on_log`]: it keeps the line, nothing else.
    pub fn handler(&self) -> LogHandler {
        let kept = self.0.clone();
        LogHandler(Arc::new(move |line: &LogLine| {
            let mut kept = kept.lock().unwrap_or_else(|e| e.into_inner());
            if kept.lines.len() < MAX_LINES {
                kept.lines.push(line.clone());
            } else {
                kept.dropped += 1;
            }
        }))
    }

    /// Hands the kept lines to the `fsic_cosim` logger, each at the level of its status
    /// (fmi2OK and fmi2Pending INFO, fmi2Warning and fmi2Discard WARNING, fmi2Error ERROR,
    /// fmi2Fatal CRITICAL), and empties the buffer.
    pub fn emit(&self, py: Python<'_>) -> PyResult<()> {
        let kept = std::mem::take(&mut *self.0.lock().unwrap_or_else(|e| e.into_inner()));
        if kept.lines.is_empty() && kept.dropped == 0 {
            return Ok(());
        }
        let logger = py.import("logging")?.call_method1("getLogger", (LOGGER,))?;
        for line in &kept.lines {
            logger.call_method1("log", (level(line.status), "%s", line.to_string()))?;
        }
        if kept.dropped > 0 {
            logger.call_method1(
                "log",
                (
                    WARNING,
                    "%s",
                    format!(
                        "{} more log lines of the FMUs were dropped (at most {MAX_LINES} are kept \
                         per call)",
                        kept.dropped
                    ),
                ),
            )?;
        }
        Ok(())
    }
}

const INFO: u8 = 20;
const WARNING: u8 = 30;
const ERROR: u8 = 40;
const CRITICAL: u8 = 50;

/// The `logging` level of a line with this status.
fn level(status: Status) -> u8 {
    match status {
        Status::Ok | Status::Pending => INFO,
        Status::Warning | Status::Discard => WARNING,
        Status::Error => ERROR,
        Status::Fatal => CRITICAL,
    }
}
