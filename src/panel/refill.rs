//! The incremental refill: a kept matrix brought from one geometry to another of the same
//! layout by refilling only the rows and columns of the bodies that changed.

use super::assembly::{self, Layout};
use super::body::Body;
use super::motion::rigid_to_rounding;

/// Refill the row-major `matrix` and `vortex` (filled for the bodies `old`) for `new`, on
/// `layout` (the layout of `new`, with the counts of `old`): the rows of each changed body and
/// every other row's columns of the changed bodies. A body moved rigidly (to rounding) keeps
/// its self-influence block, so its rows are refilled only in the other bodies' columns (a
/// drag's translation costs the couplings alone). Returns the entries computed.
pub(crate) fn refill(
    layout: &Layout,
    matrix: &mut [f64],
    vortex: &mut [f64],
    old: &[Body],
    new: &[Body],
) -> usize {
    let size = layout.size();
    let changed: Vec<bool> = old.iter().zip(new).map(|(a, b)| a != b).collect();
    if !changed.contains(&true) {
        return 0;
    }
    let own_rows: Vec<bool> = (0..size).map(|i| changed[layout.row_body(i)]).collect();
    let other_rows: Vec<bool> = own_rows.iter().map(|r| !r).collect();
    let rigid: Vec<usize> = (0..changed.len())
        .filter(|&b| changed[b])
        .filter(|&b| {
            let (o, n) = (&old[b], &new[b]);
            rigid_to_rounding(&o.contour, o.interior, &n.contour, n.interior)
        })
        .collect();
    let mut general_rows = own_rows.clone();
    for &b in &rigid {
        let rows: Vec<bool> = (0..size).map(|i| layout.row_body(i) == b).collect();
        let others: Vec<bool> = (0..layout.bodies()).map(|c| c != b).collect();
        assembly::fill_rows(layout, matrix, vortex, Some(&rows), Some(&others));
        for (g, r) in general_rows.iter_mut().zip(&rows) {
            *g &= !r;
        }
    }
    assembly::fill_rows(layout, matrix, vortex, Some(&general_rows), None);
    assembly::fill_rows(layout, matrix, vortex, Some(&other_rows), Some(&changed));
    let changed_columns: usize = (0..layout.bodies())
        .filter(|&b| changed[b])
        .map(|b| layout.body_indices(b).len())
        .sum();
    let own = own_rows.iter().filter(|&&r| r).count();
    let general = general_rows.iter().filter(|&&r| r).count();
    let rigid_rows: usize = (own - general) * size
        - rigid
            .iter()
            .map(|&b| layout.body_indices(b).len().pow(2))
            .sum::<usize>();
    general * size + rigid_rows + (size - own) * changed_columns
}
