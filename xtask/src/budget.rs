//! The shipped wasm's size budget.

use anyhow::{Result, bail};

/// The shipped wasm's budget: at most this many bytes gzipped. 1.0 MB until the lessons (issue
/// 23): the keyboard's selection, the scene described in words, the lesson checks and the free
/// flow elements added about 35 kB gzipped to 0.993 MB (the lesson text stays in
/// www/lessons.json, outside the wasm). 1.04 MB until the dense-scene solvers (issue 25): the
/// Schur drags, the f32 factorisation with f64 refinement and the hierarchical solver (cluster
/// tree, ACA with QR + SVD recompression, HODLR) made it 1.132 MB; cutting them from the page
/// would leave `forest` to a dense 6000-unknown factorisation per re-plan. Over the issue's
/// 1.0 MB target, said so in its note; the next step is panelnav's solver at opt-level z or
/// the SVD recompression native only, each measured against the page's drag time. The safety
/// filter (issue 26) and exact float parsing of scenario JSON then made it 1.152 MB. 1.18 MB
/// until panelnav's own code went from opt-level s to 3 (issue 25: at s no loop of the solver
/// vectorised), 1.157 -> 1.217 MB for paper-fig4's drags 35-39 % faster in the page and
/// cluttered's 16 % on WebGL2, unchanged on WebGPU (`Cargo.toml`'s `wasm-release` profile has
/// the figures). 1.23 MB until the vectorised velocity field with multipole far fields that
/// traces the leader's predicted path at every drag step (issue 25: 1.224 -> 1.231 MB for the
/// page's pointer-move handling in a paper-fig4 drag 84.9 -> 44.5 ms on WebGL2, 109 -> 70 ms
/// on WebGPU; docs/performance.md). 1.24 MB until the far drag (issue 25: a translated body
/// clear of the others drags without refilling its couplings, `panel/far_drag.rs` and
/// `panel/refill.rs`), 1.230 -> 1.246 MB for the page's drag re-plan at about 1000 panels
/// going 24.7 -> 4.0 ms (paper-fig4) and 33.2 -> 4.1 ms (cluttered) on WebGL2, 38.8 -> 4.5 and
/// 53.2 -> 7.8 ms on WebGPU (medians, the two builds side by side; docs/performance.md). 1.25 MB
/// until the Schur drag's frames that lead the drag, keep their near columns, check far rows on
/// spots, and narrow the static set where a dragged pillar merges with another (issue 25:
/// 1.246 -> 1.251 MB for `forest`'s page drag going 495 -> 29 ms on WebGL2 and to 49 ms on
/// WebGPU, its merges no longer a 2.5 s factorisation). 1.26 MB until the slot-flow followers'
/// heading feed-forward in still worlds (issue 26: paper-fig4's formation RMS 20.0 -> 12.0 mm,
/// the page's opening scene), the mixed-precision forward-error target, the frames' outer
/// radius by cost and the hierarchical path's sampled residual (issue 25): 1.2535 -> 1.2600 MB
/// in CI's build, 20 bytes over; the room above is for rounding, not for a feature. The
/// velocity field's series from the panels' moments and its tree over the bodies (issue 25:
/// the page's pointer-move handling in a `forest` drag 74-100 -> 42 ms on WebGL2, 103 -> 68 ms
/// on WebGPU; docs/performance.md) then took CI's build from 1.2603 to 1.2636 MB, after a
/// stable sort's 8 kB and a four-lane kernel's 3 kB were taken back out: 1.4 kB under.
const WASM_GZIP_BUDGET_BYTES: usize = 1_265_000;

/// Check the gzipped wasm of `gzip_bytes` against [`WASM_GZIP_BUDGET_BYTES`]. Over budget (or
/// not optimised) fails in CI; elsewhere it is a note (returned) and the site is still built.
pub(crate) fn wasm_budget(gzip_bytes: usize, optimised: bool, ci: bool) -> Result<Option<String>> {
    let mb = |b: usize| b as f64 / 1e6;
    if gzip_bytes <= WASM_GZIP_BUDGET_BYTES {
        return Ok(None);
    }
    let why = format!(
        "the wasm is {:.3} MB gzipped, over its budget of {:.3} MB",
        mb(gzip_bytes),
        mb(WASM_GZIP_BUDGET_BYTES)
    );
    match (ci, optimised) {
        (true, _) => bail!(
            "{why}: find what grew it (a new dependency, a generic instantiated for many types) \
             or raise WASM_GZIP_BUDGET_BYTES in xtask/src/budget.rs with a reason"
        ),
        (false, false) => Ok(Some(format!(
            "{why} without wasm-opt (install binaryen to check the budget; CI fails over it)"
        ))),
        (false, true) => Ok(Some(format!("{why}; CI fails over it"))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_wasm_budget_fails_only_in_ci() {
        let over = WASM_GZIP_BUDGET_BYTES + 1;
        assert!(
            wasm_budget(WASM_GZIP_BUDGET_BYTES, true, true)
                .unwrap()
                .is_none()
        );
        assert!(wasm_budget(over, true, true).is_err());
        assert!(wasm_budget(over, false, true).is_err());
        let note = wasm_budget(over, false, false).unwrap().unwrap();
        assert!(note.contains("without wasm-opt"), "{note}");
        let note = wasm_budget(over, true, false).unwrap().unwrap();
        assert!(note.contains("over its budget"), "{note}");
    }
}
