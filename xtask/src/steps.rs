//! The steps of `cargo xtask test`: each one timed (wall and CPU), its outcome kept for the
//! summary, and passed between processes as one line each (the site lane runs in a child).

use anyhow::{Result, bail};
use std::time::Instant;

/// How one step ended.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Outcome {
    Pass,
    Fail(String),
    Skipped(String),
}

/// One finished step: its name, outcome, wall seconds and CPU seconds (where known).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct StepResult {
    pub(crate) name: String,
    pub(crate) outcome: Outcome,
    pub(crate) wall_s: f64,
    pub(crate) cpu_s: Option<f64>,
}

/// The marker that starts a step's report line on a lane's stdout.
const REPORT_MARK: &str = "@@xtask-step";

impl StepResult {
    /// The result as one tab-separated line for the parent process (see [`Self::parse_report`]).
    pub(crate) fn report_line(&self) -> String {
        let (kind, why) = match &self.outcome {
            Outcome::Pass => ("pass", ""),
            Outcome::Fail(why) => ("fail", why.as_str()),
            Outcome::Skipped(why) => ("skipped", why.as_str()),
        };
        let cpu = self.cpu_s.map_or(String::from("-"), |c| format!("{c:.1}"));
        // A reason may span lines (an error chain); the report is one line.
        let why = why.replace(['\n', '\t'], " ");
        format!(
            "{REPORT_MARK}\t{}\t{kind}\t{:.1}\t{cpu}\t{why}",
            self.name, self.wall_s
        )
    }

    /// The result a report line carries, `None` for any other line (the lane's own output).
    pub(crate) fn parse_report(line: &str) -> Option<Self> {
        let mut fields = line
            .strip_prefix(REPORT_MARK)?
            .strip_prefix('\t')?
            .split('\t');
        let name = fields.next()?.to_string();
        let kind = fields.next()?;
        let wall_s = fields.next()?.parse().ok()?;
        let cpu_s = fields.next()?.parse().ok();
        let why = fields.next().unwrap_or("").to_string();
        let outcome = match kind {
            "pass" => Outcome::Pass,
            "fail" => Outcome::Fail(why),
            "skipped" => Outcome::Skipped(why),
            _ => return None,
        };
        Some(Self {
            name,
            outcome,
            wall_s,
            cpu_s,
        })
    }
}

/// CPU seconds (user + system) the finished child processes of this process have used so far,
/// where the system says (`/proc/self/stat` on Linux): a step's CPU time does not depend on
/// what else the machine runs, its wall time does. Each process counts its own children only,
/// so the steps of a lane running in another process do not leak into this one's figures.
fn children_cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the command name (which may hold spaces) start at state, field 3.
    let rest = &stat[stat.rfind(')')? + 2..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    // cutime and cstime are fields 16 and 17, in clock ticks (100 per second on Linux).
    let ticks: f64 = fields.get(13)?.parse::<f64>().ok()? + fields.get(14)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

/// The steps one process ran, in order, and when it started.
pub(crate) struct Steps {
    started: Instant,
    cpu_at_start: Option<f64>,
    pub(crate) results: Vec<StepResult>,
}

impl Steps {
    /// No steps yet; the clocks start now.
    pub(crate) fn new() -> Self {
        Self {
            started: Instant::now(),
            cpu_at_start: children_cpu_s(),
            results: Vec::new(),
        }
    }

    /// Run one step and keep its outcome; an error is the step's failure, and later steps run.
    pub(crate) fn run(&mut self, name: &str, f: impl FnOnce() -> Result<Outcome>) {
        let (t, cpu) = (Instant::now(), children_cpu_s());
        let outcome = f().unwrap_or_else(|e| Outcome::Fail(format!("{e:#}")));
        let cpu_s = cpu.zip(children_cpu_s()).map(|(a, b)| b - a);
        self.results.push(StepResult {
            name: name.to_string(),
            outcome,
            wall_s: t.elapsed().as_secs_f64(),
            cpu_s,
        });
    }

    /// Keep a step that did not run (its outcome says why).
    pub(crate) fn record(&mut self, name: &str, outcome: Outcome) {
        self.results.push(StepResult {
            name: name.to_string(),
            outcome,
            wall_s: 0.0,
            cpu_s: None,
        });
    }

    /// Print the summary (wall and CPU time, one line per step) and fail when any step failed.
    pub(crate) fn finish(&self, title: &str) -> Result<()> {
        let cpu = |c: Option<f64>| c.map_or(String::new(), |c| format!(", {c:.0} s CPU"));
        let total_cpu = self.cpu_at_start.zip(children_cpu_s()).map(|(a, b)| b - a);
        println!(
            "\n== {title} ({:.0} s{}) ==",
            self.started.elapsed().as_secs_f64(),
            cpu(total_cpu)
        );
        let mut failed = 0;
        for r in &self.results {
            match &r.outcome {
                Outcome::Pass => {
                    println!("  PASS     {} ({:.0} s{})", r.name, r.wall_s, cpu(r.cpu_s))
                }
                Outcome::Skipped(why) => println!("  SKIPPED  {}: {why}", r.name),
                Outcome::Fail(why) => {
                    failed += 1;
                    println!("  FAIL     {}: {why}", r.name);
                }
            }
        }
        if failed > 0 {
            bail!("{failed} step(s) failed");
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_report_line_carries_every_outcome_back_unchanged() {
        for outcome in [
            Outcome::Pass,
            Outcome::Fail("e2e: 2 checks failed".into()),
            Outcome::Skipped("no Chromium; install it".into()),
        ] {
            let r = StepResult {
                name: "browser e2e (webgpu)".into(),
                outcome,
                wall_s: 384.0,
                cpu_s: Some(21.5),
            };
            assert_eq!(StepResult::parse_report(&r.report_line()), Some(r));
        }
    }

    #[test]
    fn a_reason_over_several_lines_stays_one_report_line() {
        let r = StepResult {
            name: "dist".into(),
            outcome: Outcome::Fail("building\n\tcaused by: no space".into()),
            wall_s: 1.0,
            cpu_s: None,
        };
        let line = r.report_line();
        assert!(!line.contains('\n'));
        let back = StepResult::parse_report(&line).expect("a report line");
        assert_eq!(
            back.outcome,
            Outcome::Fail("building  caused by: no space".into())
        );
        assert_eq!(back.cpu_s, None);
    }

    #[test]
    fn a_lane_s_own_output_is_not_a_report() {
        assert_eq!(StepResult::parse_report("+ \"cargo\" \"build\""), None);
        assert_eq!(
            StepResult::parse_report("@@xtask-step\tname\tweird\t1\t-"),
            None
        );
    }
}
