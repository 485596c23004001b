//! The Verlet list of the polygons: polygon-polygon, polygon-disc and polygon-primitive
//! candidate pairs, found by the same broad phase as the discs' (NBS or the hierarchy of
//! grids) on the polygons' bounding circles, with the same skin and the same staleness rule.
//!
//! The discs' own list is left as it is: a disc-only scene never builds this one, and the
//! disc-disc pairs stay on their fast path. When polygons are present, the broad phase sees
//! the discs and the polygons' bounding circles together (discs first, then polygons, as one
//! set of circles) and keeps the pairs with a polygon in them; the disc-disc pairs it finds
//! are dropped (the discs' list has them). A candidate is a pair of circles: the narrow phase
//! (`crate::sim::polygon::narrow`) then finds the contact points.

use super::{Broad, Candidates, DetectInput, HGrid, Nbs};
use crate::sim::polygon::PointFeature;
use crate::sim::walls::Primitive;
use glam::DVec2;

/// The polygons' list and the buffers that build it.
#[derive(Clone, Debug, Default)]
pub struct PolygonList {
    /// Polygon-polygon pairs `[p, q]`, `p < q`, sorted.
    pub(crate) pairs: Vec<[u32; 2]>,
    /// Polygon-disc pairs `[polygon, disc]`, sorted.
    pub(crate) discs: Vec<[u32; 2]>,
    /// Polygon-primitive pairs `[polygon, primitive]`, sorted.
    pub(crate) walls: Vec<[u32; 2]>,
    /// Gap below which a pair was listed at the last build (m).
    pub(crate) cutoff: f64,
    /// Bound on any point of a disc or a polygon's displacement since the last build (m).
    pub(crate) travel: f64,
    /// Bound on any wall point's displacement since the last build (m).
    pub(crate) wall_travel: f64,
    /// False until built, and after anything that changes the particles or the walls present.
    pub(crate) valid: bool,
    /// Rebuilds so far.
    pub(crate) builds: u64,
    cand: Candidates,
    pos: Vec<DVec2>,
    radius: Vec<f64>,
    nbs: Nbs,
    hgrid: HGrid,
}

/// What the polygons' broad phase reads: the discs' circles, the polygons' bounding circles,
/// the primitives present, the step's margin.
#[derive(Clone, Copy)]
pub struct PolygonInput<'a> {
    /// Disc centres.
    pub disc_pos: &'a [DVec2],
    /// Disc radii.
    pub disc_radius: &'a [f64],
    /// Polygon centroids.
    pub pos: &'a [DVec2],
    /// Polygon bounding radii (about the centroids).
    pub radius: &'a [f64],
    /// Wall primitives.
    pub prims: &'a [Primitive],
    /// Which primitives exist now.
    pub active: &'a [bool],
    /// Gap below which a pair is a candidate (m).
    pub margin: f64,
}

impl PolygonList {
    /// True when the list no longer covers every pair within `margin` (the discs' rule, with
    /// `travel` bounding the motion of every point of a particle, turning included).
    pub fn stale(&self, margin: f64) -> bool {
        !self.valid
            || 2.0 * self.travel + margin > self.cutoff
            || self.travel + self.wall_travel + margin > self.cutoff
    }

    /// Counts a step in which no point of a disc or polygon moved more than `travel`.
    pub(crate) fn moved(&mut self, travel: f64) {
        self.travel += travel;
    }

    /// Rebuilds the list with every pair within `skin + input.margin`. `broad` is the scene's
    /// broad phase; NBS's cells are of the largest diameter, so with circles of very different
    /// sizes (a polygon among small discs) the hierarchy is taken instead.
    pub fn rebuild(&mut self, input: &PolygonInput, skin: f64, broad: Broad) {
        let nd = input.disc_pos.len();
        self.pos.clear();
        self.pos.extend_from_slice(input.disc_pos);
        self.pos.extend_from_slice(input.pos);
        self.radius.clear();
        self.radius.extend_from_slice(input.disc_radius);
        self.radius.extend_from_slice(input.radius);
        let cutoff = skin + input.margin;
        let all = DetectInput {
            pos: &self.pos,
            radius: &self.radius,
            prims: input.prims,
            active: input.active,
            margin: cutoff,
        };
        let (lo, hi) = self
            .radius
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(lo, hi), &r| {
                (lo.min(r), hi.max(r))
            });
        match broad {
            Broad::Nbs if hi <= 2.0 * lo => self.nbs.detect(&all, &mut self.cand),
            _ => self.hgrid.detect(&all, &mut self.cand),
        }
        let n = nd as u32;
        self.pairs.clear();
        self.discs.clear();
        for &[i, j] in &self.cand.discs {
            let (i, j) = (i.min(j), i.max(j));
            if i >= n {
                self.pairs.push([i - n, j - n]);
            } else if j >= n {
                self.discs.push([j - n, i]);
            }
        }
        self.walls.clear();
        self.walls.extend(
            self.cand
                .walls
                .iter()
                .filter(|w| w[0] >= n)
                .map(|&[i, k]| [i - n, k]),
        );
        self.pairs.sort_unstable();
        self.discs.sort_unstable();
        self.walls.sort_unstable();
        self.cutoff = cutoff;
        self.travel = 0.0;
        self.wall_travel = 0.0;
        self.valid = true;
        self.builds += 1;
    }

    /// Rebuilds so far.
    pub fn builds(&self) -> u64 {
        self.builds
    }

    /// The pairs listed: polygon-polygon, polygon-disc, polygon-primitive.
    pub fn counts(&self) -> [usize; 3] {
        [self.pairs.len(), self.discs.len(), self.walls.len()]
    }
}

/// What the other body of a polygon contact is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum PolygonPair {
    /// Another polygon (`b` its index, above the first's).
    Polygon,
    /// A disc (`b` its index).
    Disc,
    /// A wall primitive (`b` its index).
    Wall,
}

/// A contact point of a polygon, kept from step to step for its tangential history under the
/// key `(pair, a, b, feature)`: it lasts while that feature touches, even as it slides across
/// edges, and a face contact's two ends keep their own histories.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PolygonContact {
    /// What `b` is.
    pub pair: PolygonPair,
    /// The polygon (the first of a polygon-polygon pair).
    pub a: u32,
    /// The other polygon, the disc or the wall primitive.
    pub b: u32,
    /// The feature of the pair that touches ([`PointFeature`]).
    pub feature: PointFeature,
    /// Tangential spring force along `normal.perp()` (N): the history carried on.
    pub ft: f64,
    /// Tangential force applied at the last evaluation (N): the spring plus Rayleigh's
    /// tangential dashpot, capped.
    pub ft_total: f64,
    /// Rolling resistance moment on `a` (N m).
    pub mr: f64,
    /// Normal force of the last step (N).
    pub normal_force: f64,
    /// Unit normal, from `b` towards `a`.
    pub normal: DVec2,
    /// Contact point.
    pub point: DVec2,
    /// Overlap (m).
    pub overlap: f64,
}

/// The key a polygon contact's history is kept under.
pub type PolygonKey = (PolygonPair, u32, u32, PointFeature);

impl PolygonContact {
    /// The key of its history.
    #[inline]
    pub fn key(&self) -> PolygonKey {
        (self.pair, self.a, self.b, self.feature)
    }

    /// The force on `a` (N): normal plus tangential.
    pub fn force(&self) -> DVec2 {
        super::contact::applied(self.normal, self.normal_force, self.ft_total)
    }
}

/// What the world keeps for its polygons' contacts: the list, the contacts of the last
/// evaluation (sorted by key), the polygons' largest predicted point speed, and scratch.
#[derive(Clone, Debug, Default)]
pub struct PolygonState {
    /// The polygons' Verlet list.
    pub(crate) list: PolygonList,
    /// Contacts of the last evaluation, sorted by [`PolygonContact::key`].
    pub(crate) contacts: Vec<PolygonContact>,
    /// Largest predicted speed of a point of a polygon (m/s).
    pub(crate) speed: f64,
    /// The step's gap below which a polygon pair is checked (m): what the fastest points can
    /// close within half a step, as the discs' margin.
    pub(crate) margin: f64,
    /// The parts of the contact pass (one per thread), with the contacts each is making and
    /// its scratch.
    pub(crate) parts: Vec<crate::sim::forces::PolygonPart>,
}

impl PolygonState {
    /// The polygons' Verlet list.
    pub fn list(&self) -> &PolygonList {
        &self.list
    }
}
