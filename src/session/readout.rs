//! What viewers read out about a session, as plain serialisable structs: the status line and
//! metrics, the live plot's series, the legend with a front-end's note. The page reads them as
//! JSON ([`to_json`]); the window formats them into its title.

use super::Session;
use crate::error::{Error, Result};
use crate::sim::Simulation;
use serde::Serialize;

/// Status and metrics of a session.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Readout {
    /// What the run is doing (`running`, `paused`, `reached the target`, ...).
    pub status: &'static str,
    /// Paused by the user.
    pub paused: bool,
    /// Simulated time (s).
    pub sim_time_s: f64,
    /// Re-plans so far.
    pub replans: usize,
    /// Panels in the current plan.
    pub panels: usize,
    /// Time of the last re-plan (ms).
    pub last_solve_ms: f64,
    /// Mean re-plan time (ms).
    pub mean_solve_ms: f64,
    /// How the planner solved the last re-plan: `far-drag` (a drag step of a translated body
    /// clear of the others, nothing refilled), `schur` (a drag step on the static bodies'
    /// factorisation), `incremental`, `factorised`, `hierarchical`.
    pub last_replan_path: &'static str,
    /// Time of the last re-plan (ms), the same re-plan as `last_replan_path`.
    pub last_replan_ms: f64,
    /// Why the last re-plan did not take its fastest path (`null` when it did).
    pub last_replan_fallback: Option<&'static str>,
    /// Simulation steps per displayed frame.
    pub steps_per_frame: u32,
    /// Robots in the run.
    pub robots: usize,
    /// The obstacle last picked, if any.
    pub selected: Option<usize>,
}

impl Readout {
    /// The read-out of `session` now.
    pub fn of(session: &Session) -> Readout {
        let sim = &session.sim;
        Readout {
            status: session.status_text(),
            paused: session.paused,
            sim_time_s: sim.time_s(),
            replans: sim.events().len(),
            panels: sim.bodies().iter().map(|b| b.panel_count()).sum(),
            last_solve_ms: sim.events().last().map_or(0.0, |e| e.solve_ms),
            mean_solve_ms: sim.timing(0.0).mean_replan_ms,
            last_replan_path: sim.last_replan().path.name(),
            last_replan_ms: sim.events().last().map_or(0.0, |e| e.solve_ms),
            last_replan_fallback: sim.last_replan().fallback,
            steps_per_frame: session.steps_per_frame,
            robots: sim.robots().len(),
            selected: session.selected,
        }
    }

    /// Simulated time as the page shows it (`12.3 s`).
    pub fn sim_time_text(&self) -> String {
        format!("{:.1} s", self.sim_time_s)
    }

    /// Re-plan times as the page shows them (`1.23 ms (mean 1.10 ms)`).
    pub fn solve_text(&self) -> String {
        format!(
            "{:.2} ms (mean {:.2} ms)",
            self.last_solve_ms, self.mean_solve_ms
        )
    }
}

/// One inter-agent distance over time.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlotSeries {
    /// `d01`, `d12`, ...
    pub label: String,
    /// The desired distance (m).
    pub desired: f64,
    /// The distance at each sample time (m).
    pub values: Vec<f64>,
}

/// The live plot: inter-agent distances and the leader's speed against time.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlotData {
    /// Sample times (s).
    pub t: Vec<f64>,
    /// One series per formation pair.
    pub series: Vec<PlotSeries>,
    /// The leader's commanded speed at each sample (m/s).
    pub speed: Vec<f64>,
}

impl PlotData {
    /// Most samples per series.
    pub const MAX_SAMPLES: usize = 600;

    /// The recorded run of `sim`, thinned to at most [`PlotData::MAX_SAMPLES`] samples.
    pub fn of(sim: &Simulation) -> PlotData {
        let log = sim.log();
        let stride = log.len().div_ceil(Self::MAX_SAMPLES).max(1);
        let samples = || log.iter().step_by(stride);
        let series = sim
            .scenario()
            .formation
            .distances
            .iter()
            .enumerate()
            .map(|(k, &(i, j, desired))| PlotSeries {
                label: format!("d{i}{j}"),
                desired,
                values: samples()
                    .map(|r| r.distances_m.get(k).copied().unwrap_or(f64::NAN))
                    .collect(),
            })
            .collect();
        PlotData {
            t: samples().map(|r| r.time_s).collect(),
            series,
            speed: samples()
                .map(|r| r.commands.first().map_or(0.0, |c| c[0]))
                .collect(),
        }
    }
}

/// A legend (whatever the renderer says its colours mean) with where the particles run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LegendReadout<L: Serialize> {
    /// The renderer's legend, its fields at the top level.
    #[serde(flatten)]
    pub legend: L,
    /// Where the particles run, or why they do not.
    pub particles: String,
}

/// `value` as JSON text.
pub fn to_json<T: Serialize>(value: &T) -> Result<String> {
    // The read-outs are plain data: a failure here is a bug, not something the page asked.
    serde_json::to_string(value).map_err(|e| Error::Internal(format!("read-out to JSON: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::presets;

    #[test]
    fn readout_and_plot_serialise_with_the_names_the_page_reads() {
        let mut s = Session::new(presets::preset("paper-fig4").unwrap(), None).unwrap();
        for k in 0..5 {
            s.tick(k as f64).unwrap();
        }
        let r = Readout::of(&s);
        assert_eq!(r.status, "running");
        assert!(r.sim_time_s > 0.0 && r.replans > 0 && r.panels > 0);
        assert!(r.sim_time_text().ends_with(" s"));
        assert!(r.solve_text().contains("mean"));
        let v: serde_json::Value = serde_json::from_str(&to_json(&r).unwrap()).unwrap();
        assert_eq!(v["status"], "running");
        assert_eq!(v["steps_per_frame"], 2);
        assert_eq!(v["robots"], 3);
        assert!(v["selected"].is_null());

        let p = PlotData::of(&s.sim);
        let v: serde_json::Value = serde_json::from_str(&to_json(&p).unwrap()).unwrap();
        let n = v["t"].as_array().unwrap().len();
        assert!(n > 0 && n <= PlotData::MAX_SAMPLES);
        assert_eq!(v["series"].as_array().unwrap().len(), 3);
        assert_eq!(v["series"][0]["label"], "d01");
        assert_eq!(v["series"][0]["values"].as_array().unwrap().len(), n);
        assert!(v["series"][2]["desired"].as_f64().unwrap() > 0.0);
        assert_eq!(v["speed"].as_array().unwrap().len(), n);
    }

    #[test]
    fn the_plot_is_thinned_and_the_legend_flattened() {
        let mut s = Session::new(presets::preset("paper-fig4").unwrap(), None).unwrap();
        s.steps_per_frame = 50;
        for k in 0..30 {
            s.tick(k as f64).unwrap();
        }
        assert!(s.sim.log().len() > PlotData::MAX_SAMPLES);
        assert!(PlotData::of(&s.sim).t.len() <= PlotData::MAX_SAMPLES);

        #[derive(Serialize)]
        struct L {
            speed_max_mps: f64,
        }
        let json = to_json(&LegendReadout {
            legend: L { speed_max_mps: 0.5 },
            particles: "none".into(),
        })
        .unwrap();
        assert_eq!(json, r#"{"speed_max_mps":0.5,"particles":"none"}"#);
    }
}
