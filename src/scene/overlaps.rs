//! The check of initial overlaps: discs crowded onto one place first, in time linear in the
//! discs, then the overlaps the contact detection finds, each refusal listing the first pairs
//! and how many more.

use super::SceneError;
use crate::sim::detect::{Candidates, DetectInput, Nbs};
use crate::sim::walls::compile;
use crate::sim::{Discs, Wall};
use glam::DVec2;

/// How many overlapping pairs an error lists before it says "and N more".
const LISTED_PAIRS: usize = 10;

/// Discs whose centres share a square of side a quarter of the smallest diameter (the
/// diagonal is 0.71 of the smallest radius): every such pair overlaps by more than 1.29 of the
/// smaller radius, above any bound a scene may set (`max_overlap` <= 1). Returns the first
/// `LISTED_PAIRS` of them (by disc index) and their count, in time and memory linear in N
/// whatever the crowding: 20,000 discs on one point are 2e8 pairs, which the contact
/// detection would list one by one.
fn crowded(discs: &Discs) -> (Vec<[usize; 2]>, u128) {
    let rmin = discs.radius.iter().copied().fold(f64::INFINITY, f64::min);
    let side = 0.5 * rmin;
    // Cells counted from the lowest corner: 20,000 discs at x = -1e308 are in cell 0, not at
    // -4e310, which is no float.
    let lo = discs
        .pos
        .iter()
        .fold(DVec2::splat(f64::INFINITY), |lo, p| lo.min(*p));
    // The discs of each occupied cell, in index order; a hash map, so time stays linear. Its
    // order does not matter: the count is a sum, and the pairs kept are the smallest.
    let mut cells: std::collections::HashMap<(u64, u64), Vec<usize>> =
        std::collections::HashMap::with_capacity(discs.len());
    for i in 0..discs.len() {
        let p = (discs.pos[i] - lo) / side;
        let (x, y) = (p.x.floor(), p.y.floor());
        // A centre too far out for its cell to be a float is left to the detection.
        if x.is_finite() && y.is_finite() {
            cells.entry((x.to_bits(), y.to_bits())).or_default().push(i);
        }
    }
    let mut first: Vec<[usize; 2]> = Vec::new();
    let mut count: u128 = 0;
    for members in cells.values().filter(|m| m.len() > 1) {
        let m = members.len() as u128;
        count += m * (m - 1) / 2;
        // Within the cell, the smallest pairs are those of its first discs.
        'cell: for (a, &i) in members.iter().enumerate() {
            for (b, &j) in members.iter().enumerate().skip(a + 1) {
                first.push([i, j]);
                if b - a >= LISTED_PAIRS {
                    break 'cell;
                }
            }
        }
        if first.len() > 4 * LISTED_PAIRS {
            first.sort_unstable();
            first.truncate(LISTED_PAIRS);
        }
    }
    first.sort_unstable();
    first.truncate(LISTED_PAIRS);
    (first, count)
}

/// Refuses discs that overlap each other or a wall by more than `fraction` of the (smaller)
/// radius, listing the first pairs and saying how many more; discs crowded onto one place are
/// found first ([`crowded`]), before the detection, whose candidates are then bounded.
pub fn check_overlaps(
    discs: &Discs,
    walls: &[Wall],
    time: f64,
    fraction: f64,
) -> Result<(), SceneError> {
    check_crowding(discs, fraction)?;
    detected_overlaps(discs, walls, time, fraction)
}

/// Refuses discs crowded onto one place ([`crowded`]): checked for a saved state too, whose
/// overlaps are not, since the first detection of the run would list every pair of them.
pub fn check_crowding(discs: &Discs, fraction: f64) -> Result<(), SceneError> {
    let (first, count) = crowded(discs);
    if count > 0 {
        let listed: Vec<String> = first
            .iter()
            .map(|&[i, j]| {
                let r = discs.radius[i].min(discs.radius[j]);
                let overlap =
                    discs.radius[i] + discs.radius[j] - discs.pos[i].distance(discs.pos[j]);
                format!("discs {i} and {j} by {:.1}%", 100.0 * overlap / r)
            })
            .collect();
        let more = count - listed.len() as u128;
        return Err(refusal(
            fraction,
            &listed,
            &format!("at least {more} more pairs"),
            &format!(
                "{count} pairs of discs crowded onto squares of side a quarter of the smallest \
                 diameter"
            ),
            more > 0,
        ));
    }
    Ok(())
}

/// The overlaps found by the contact detection, once crowding is ruled out (its candidates
/// are then as many as the discs times a constant of the packing).
fn detected_overlaps(
    discs: &Discs,
    walls: &[Wall],
    time: f64,
    fraction: f64,
) -> Result<(), SceneError> {
    let (mut prims, _) = compile(walls);
    for p in &mut prims {
        if let Some(m) = &walls[p.wall as usize].motion {
            p.shape = p.shape.placed(m, time);
        }
    }
    let active: Vec<bool> = prims
        .iter()
        .map(|p| walls[p.wall as usize].is_present(time))
        .collect();
    let mut cand = Candidates::default();
    Nbs::new().detect(
        &DetectInput {
            pos: &discs.pos,
            radius: &discs.radius,
            prims: &prims,
            active: &active,
            margin: 0.0,
        },
        &mut cand,
    );
    cand.sort();
    // Counted in full, listed up to LISTED_PAIRS: a packing with every contact too deep has as
    // many pairs as discs, and a message of them all would not be read.
    let mut bad = Vec::new();
    let mut total = 0usize;
    let mut note = |line: String| {
        total += 1;
        if bad.len() < LISTED_PAIRS {
            bad.push(line);
        }
    };
    for &[i, j] in &cand.discs {
        let (i, j) = (i as usize, j as usize);
        let r = discs.radius[i].min(discs.radius[j]);
        let overlap = discs.radius[i] + discs.radius[j] - discs.pos[i].distance(discs.pos[j]);
        if overlap > fraction * r {
            note(format!("discs {i} and {j} by {:.1}%", 100.0 * overlap / r));
        }
    }
    // A disc against two segments of one wall is one pair (candidates are sorted by disc,
    // then primitive, and a wall's primitives follow one another).
    let mut last = None;
    for &[i, p] in &cand.walls {
        let i = i as usize;
        let r = discs.radius[i];
        let overlap = r - prims[p as usize].shape.foot(discs.pos[i]).distance;
        let w = prims[p as usize].wall;
        if overlap > fraction * r && last != Some((i, w)) {
            last = Some((i, w));
            note(format!(
                "disc {i} and wall {w} by {:.1}%",
                100.0 * overlap / r
            ));
        }
    }
    if total == 0 {
        return Ok(());
    }
    let more = total - bad.len();
    Err(refusal(
        fraction,
        &bad,
        &format!("{more} more"),
        "raise settings.max_initial_overlap to accept them",
        more > 0,
    ))
}

/// The refusal of initial overlaps: the pairs `listed`, then `; and {more}` if `any_more`,
/// then `({note})`.
fn refusal(fraction: f64, listed: &[String], more: &str, note: &str, any_more: bool) -> SceneError {
    let mut message = format!(
        "overlap above {:.1}% of the smaller radius at the start: {}",
        100.0 * fraction,
        listed.join("; ")
    );
    if any_more {
        message.push_str(&format!("; and {more}"));
    }
    message.push_str(&format!(" ({note})"));
    SceneError::invalid("discs", message)
}
