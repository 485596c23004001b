//! Contact detection: which discs are near which discs and wall primitives (the broad phase,
//! kept in the Verlet list), and the narrow phase of a pair ([`contact`]).
//!
//! Three detectors give the same set of candidates: [`Nbs`], Munjiza's linear-time grid with
//! cells of the largest diameter; [`HGrid`], a hierarchy of grids, one per group of size
//! classes, whose cost does not grow with the size ratio; and [`brute_force`], the O(N^2)
//! reference for tests and benchmarks. A candidate is a pair whose gap is below `margin`
//! ([`contact::within_reach`]). The Verlet list ([`neighbours`]) is built by the first or the
//! second with the margin grown by its skin.

mod brute;
pub mod contact;
mod hgrid;
mod nbs;
pub mod neighbours;
pub mod polygons;

pub use brute::brute_force;
pub use hgrid::HGrid;
pub use nbs::Nbs;
pub use neighbours::{Broad, Link, Near, NearPart, Neighbours};

use crate::sim::walls::{PrimShape, Primitive};
use contact::{wall_within_reach, within_reach};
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
    let dist2 = input.pos[i].distance_squared(input.pos[j]);
    within_reach(dist2, input.radius[i] + input.radius[j], input.margin)
}

/// True when disc `i` is within `margin` of touching primitive `p`.
#[inline]
fn near_wall(input: &DetectInput, i: usize, p: &PrimShape) -> bool {
    wall_within_reach(p.foot(input.pos[i]).distance, input.radius[i], input.margin)
}

#[cfg(test)]
mod tests;
