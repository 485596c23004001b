//! Broad and narrow phase: which discs are near which discs and wall primitives.
//!
//! Two detectors give the same set of candidates: [`Nbs`], Munjiza's linear-time grid, used
//! by every run, and [`brute_force`], the O(N^2) reference for tests and benchmarks. A
//! candidate is a pair whose gap is below `margin`, so that a contact starting part-way
//! through the next step is seen in time.

mod brute;
mod nbs;

pub use brute::brute_force;
pub use nbs::Nbs;

use super::walls::{PrimShape, Primitive};
use glam::DVec2;

/// What the detectors read.
#[derive(Clone, Copy)]
pub struct DetectInput<'a> {
    /// Disc centres.
    pub pos: &'a [DVec2],
    /// Disc radii.
    pub radius: &'a [f64],
    /// Wall primitives.
    pub prims: &'a [Primitive],
    /// Which primitives exist now (walls present in their time window).
    pub active: &'a [bool],
    /// Gap below which a pair is a candidate (m).
    pub margin: f64,
}

/// Pairs found: disc-disc `[i, j]` with `i < j`, and disc-primitive `[disc, primitive]`.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Candidates {
    /// Disc-disc pairs.
    pub discs: Vec<[u32; 2]>,
    /// Disc-wall pairs.
    pub walls: Vec<[u32; 2]>,
}

impl Candidates {
    /// Empties both lists, keeping their memory.
    pub fn clear(&mut self) {
        self.discs.clear();
        self.walls.clear();
    }

    /// Sorts both lists, for comparison between detectors.
    pub fn sort(&mut self) {
        self.discs.sort_unstable();
        self.walls.sort_unstable();
    }
}

/// True when discs `i` and `j` are within `margin` of touching.
#[inline]
fn near_discs(input: &DetectInput, i: usize, j: usize) -> bool {
    let reach = input.radius[i] + input.radius[j] + input.margin;
    input.pos[i].distance_squared(input.pos[j]) < reach * reach
}

/// True when disc `i` is within `margin` of touching primitive `p`.
#[inline]
fn near_wall(input: &DetectInput, i: usize, p: &PrimShape) -> bool {
    p.foot(input.pos[i]).distance < input.radius[i] + input.margin
}

#[cfg(test)]
mod tests;
