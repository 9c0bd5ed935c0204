//! A lane of `cargo xtask test` that runs beside the others in a child process of xtask: its
//! output is printed line by line with the lane's name in front, and its steps come back as
//! report lines (see [`crate::steps::StepResult::report_line`]).
//!
//! Why a process and not a thread: each process's CPU figures count its own children only,
//! so the two lanes' per-step CPU times stay apart, and the lane's commands can inherit pipes
//! that label their output without any change to how the steps run them.

use crate::steps::{Outcome, StepResult};
use anyhow::{Context, Result};
use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Child, Command, Stdio};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

/// The variable that tells a child xtask to report its steps as lines, not as a summary.
pub(crate) const REPORT_ENV: &str = "PANELNAV_XTASK_REPORT";

/// Whether this xtask is a lane's child (see [`REPORT_ENV`]).
pub(crate) fn reporting() -> bool {
    std::env::var_os(REPORT_ENV).is_some()
}

/// A lane running in a child process.
pub(crate) struct Lane {
    name: String,
    child: Child,
    readers: Vec<JoinHandle<()>>,
    reports: Arc<Mutex<Vec<StepResult>>>,
}

/// Print each line of `from` with `label` in front (to stdout or stderr as it came), keeping
/// report lines aside.
fn relay(
    from: impl Read + Send + 'static,
    label: String,
    to_stderr: bool,
    reports: Arc<Mutex<Vec<StepResult>>>,
) -> JoinHandle<()> {
    std::thread::spawn(move || {
        // After a failed write (a closed terminal) the pipe is still drained, or the lane
        // would block on a full pipe; the summary says how it ended.
        let mut printing = true;
        for line in BufReader::new(from).lines() {
            let Ok(line) = line else { break };
            if let Some(report) = StepResult::parse_report(&line) {
                reports
                    .lock()
                    .unwrap_or_else(std::sync::PoisonError::into_inner)
                    .push(report);
                continue;
            }
            if !printing {
                continue;
            }
            let written = if to_stderr {
                writeln!(std::io::stderr().lock(), "{label} | {line}")
            } else {
                writeln!(std::io::stdout().lock(), "{label} | {line}")
            };
            printing = written.is_ok();
        }
    })
}

impl Lane {
    /// Start `xtask` again with `args` as the lane called `name`.
    pub(crate) fn spawn(name: &str, args: &[&str]) -> Result<Self> {
        let exe = std::env::current_exe().context("finding the xtask binary to start a lane")?;
        let mut child = Command::new(exe)
            .args(args)
            .env(REPORT_ENV, "1")
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .with_context(|| format!("starting the {name} lane"))?;
        let reports = Arc::new(Mutex::new(Vec::new()));
        let mut readers = Vec::new();
        if let Some(out) = child.stdout.take() {
            readers.push(relay(out, name.to_string(), false, reports.clone()));
        }
        if let Some(err) = child.stderr.take() {
            readers.push(relay(err, name.to_string(), true, reports.clone()));
        }
        Ok(Self {
            name: name.to_string(),
            child,
            readers,
            reports,
        })
    }

    /// Wait for the lane and return its steps; a lane that died without reporting them all
    /// gives a failed step that says so.
    pub(crate) fn join(mut self, expected: &[&str]) -> Vec<StepResult> {
        let status = self.child.wait();
        for r in self.readers.drain(..) {
            // A relay thread only stops at the end of its pipe; a panic in it lost lines, not steps.
            if r.join().is_err() {
                eprintln!("note: the {} lane's output relay stopped early", self.name);
            }
        }
        let mut results = std::mem::take(
            &mut *self
                .reports
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner),
        );
        for name in expected {
            if !results.iter().any(|r| r.name == *name) {
                let why = match &status {
                    Ok(s) => format!(
                        "the {} lane ended ({s}) before this step reported",
                        self.name
                    ),
                    Err(e) => format!("waiting for the {} lane: {e}", self.name),
                };
                results.push(StepResult {
                    name: name.to_string(),
                    outcome: Outcome::Fail(why),
                    wall_s: 0.0,
                    cpu_s: None,
                });
            }
        }
        results
    }
}
