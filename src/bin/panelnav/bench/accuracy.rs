//! `panelnav bench accuracy`: the accuracy lesson on the command line. Every panel method's max
//! velocity error against the exact flow past the cylinder preset's cylinder (see
//! `panelnav::panel::accuracy`), at N = 8 to 256 panels, with the time the curve took.

use crate::wall_ms;
use anyhow::Result;
use panelnav::panel::accuracy::CURVE_PANELS;
use panelnav::sim::cylinder_case::cylinder_case;
use panelnav::sim::presets;

/// Print the table (or, with `json`, one JSON object: the curve plus `curve_ms`).
pub fn run(json: bool) -> Result<()> {
    let sc = presets::preset("cylinder")?;
    let case = cylinder_case(&sc)?;
    let t0 = wall_ms();
    let curve = case.curve(&CURVE_PANELS)?;
    let curve_ms = wall_ms() - t0;
    if json {
        let mut v = serde_json::to_value(&curve)?;
        v["curve_ms"] = serde_json::json!(curve_ms);
        out!("{v}");
        return Ok(());
    }
    out!(
        "max |v - v_exact| / U on the ring r = {:.3} m around the cylinder preset's cylinder \
         (R = {:.3} m, U = {:?} m/s, circulation {} m^2/s, no sink)",
        curve.ring_radius_m,
        case.radius_m,
        case.freestream_mps,
        case.circulation_m2ps
    );
    out_part!("{:>6}", "N");
    for m in &curve.methods {
        out_part!(" {:>14}", m.name);
    }
    out!();
    for (i, n) in CURVE_PANELS.iter().enumerate() {
        out_part!("{n:>6}");
        for m in &curve.methods {
            out_part!(" {:>14.3e}", m.max_error[i]);
        }
        out!();
    }
    out!("computed in {curve_ms:.1} ms");
    Ok(())
}
