//! The polygons' part of each phase of the step, one call per phase from `step.rs` (and
//! none at all in a disc-only scene): the drift and kick of the polygons, the upkeep of their
//! Verlet list, the start of a world with polygons.

use crate::sim::detect::polygons::{PolygonContact, PolygonInput};
use crate::sim::error::SimError;
use crate::sim::integrate::{self, Bounds};
use crate::sim::world::World;

impl World {
    /// Integrate, first half, for the polygons (with `kick`, the second half kick of the
    /// step before first): drifted, their cores placed; the polygons' list counts the step's
    /// travel, the larger of the discs' (`disc_travel`) and the polygons' points'.
    pub(in crate::sim) fn drift_polygons(
        &mut self,
        kick: Option<&Bounds>,
        disc_travel: f64,
    ) -> Result<(), SimError> {
        let s = &self.settings;
        let out = integrate::polygons::drift(&mut self.polygons, s.gravity, s.dt, kick);
        if let (Some(i), Some(b)) = (out.fault, kick) {
            return Err(self.polygon_fault(i, b));
        }
        self.poly.speed = out.speed;
        self.poly.list.moved(out.travel.max(disc_travel));
        Ok(())
    }

    /// Integrate, second half, for the polygons.
    pub(in crate::sim) fn kick_polygons(&mut self, bounds: &Bounds) -> Result<(), SimError> {
        match integrate::polygons::kick(&mut self.polygons, self.settings.dt, bounds) {
            Some(i) => Err(self.polygon_fault(i, bounds)),
            None => Ok(()),
        }
    }

    /// The divergence of polygon `i`, at fault after a kick.
    fn polygon_fault(&self, i: usize, bounds: &Bounds) -> SimError {
        let reason = integrate::polygons::sound(&self.polygons, i, bounds)
            .err()
            .unwrap_or_else(|| "at fault after its kick".into());
        self.polygon_divergence(i, reason)
    }

    /// Detect, for the polygons: the step's margin from the fastest points (discs' and
    /// polygons') and walls, the polygons' list rebuilt when it may miss a pair. `wall_travel`
    /// is what the fastest wall point may have moved since the last evaluation.
    pub(in crate::sim) fn detect_polygons(&mut self, wall_travel: f64) {
        let h = 0.5 * self.settings.dt;
        let speed = self.scratch.vmax_pred.max(self.poly.speed);
        let size = self.scratch.max_radius.max(self.polygons.max_radius());
        let margin = 1.1 * (2.0 * speed + self.scratch.wall_speed) * h + 1e-9 * size;
        self.poly.margin = margin;
        self.poly.list.wall_travel += wall_travel;
        if self.settings.skin == 0.0 || self.poly.list.stale(margin) {
            let radius: Vec<f64> = (0..self.polygons.len())
                .map(|i| self.polygons.radius(i))
                .collect();
            let input = PolygonInput {
                disc_pos: &self.discs.pos,
                disc_radius: &self.discs.radius,
                pos: &self.polygons.pos,
                radius: &radius,
                prims: self.walls.prims(),
                active: self.walls.active(),
                margin,
            };
            let (skin, broad) = (self.settings.skin, self.settings.broad);
            self.poly.list.rebuild(&input, skin, broad);
        }
    }

    /// A new world's polygons: the cores placed, the predicted speeds, the list built and the
    /// saved contacts' history taken over (`contacts`, sorted by key).
    pub(in crate::sim) fn start_polygons(&mut self, mut contacts: Vec<PolygonContact>) {
        if self.polygons.is_empty() {
            return;
        }
        self.polygons.place();
        self.poly.speed = (0..self.polygons.len())
            .map(|i| {
                self.polygons.vel[i].length()
                    + self.polygons.radius(i) * self.polygons.omega[i].abs()
            })
            .fold(0.0, f64::max);
        contacts.sort_by_key(|c| c.key());
        self.poly.contacts = contacts;
        self.poly.list.valid = false;
        self.detect_polygons(0.0);
    }

    /// The wall loads of the saved polygon contacts (a reopened state reports the loads of the
    /// run it came from), added after the discs' as the evaluation adds them.
    pub(in crate::sim) fn restore_polygon_wall_loads(&mut self) {
        for c in &self.poly.contacts {
            if c.pair == crate::sim::detect::polygons::PolygonPair::Wall {
                let w = self.walls.prims()[c.b as usize].wall as usize;
                self.wall_force[w] -= c.force();
            }
        }
    }
}

/// One overlap of a polygon with another body, found before a world is made.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PolygonOverlap {
    /// What the other body is.
    pub pair: crate::sim::detect::polygons::PolygonPair,
    /// The polygon.
    pub a: usize,
    /// The other polygon, the disc, or the wall (its index among the walls).
    pub b: usize,
    /// The overlap (m).
    pub overlap: f64,
    /// The length it is measured against: the smaller rounding (or disc) radius (m).
    pub size: f64,
}

/// The first overlap of a polygon deeper than `fraction` of the smaller rounding radius (of a
/// disc, its radius) with another polygon, a disc or a wall present at time `t`, by the
/// polygons' broad phase and narrow phase: what a scene checks before its world is made (a
/// world's first evaluation would stop at an overlap beyond the run's bound, naming no pair).
pub fn polygon_overlap(
    polygons: &crate::sim::Polygons,
    discs: &crate::sim::Discs,
    walls: &[crate::sim::Wall],
    t: f64,
    fraction: f64,
) -> Option<PolygonOverlap> {
    use crate::sim::detect::polygons::{PolygonList, PolygonPair};
    use crate::sim::polygon::narrow::{polygon_disc, polygon_polygon};
    use crate::sim::polygon::walls::polygon_walls;
    if polygons.is_empty() {
        return None;
    }
    let mut set = crate::sim::walls::WallSet::new(walls.to_vec());
    set.place(t);
    let radius: Vec<f64> = (0..polygons.len()).map(|i| polygons.radius(i)).collect();
    let mut list = PolygonList::default();
    let input = PolygonInput {
        disc_pos: &discs.pos,
        disc_radius: &discs.radius,
        pos: &polygons.pos,
        radius: &radius,
        prims: set.prims(),
        active: set.active(),
        margin: 0.0,
    };
    list.rebuild(&input, 0.0, crate::sim::Broad::Hierarchical);
    let deepest = |points: &[crate::sim::polygon::PointContact]| {
        points.iter().map(|c| c.overlap).fold(0.0, f64::max)
    };
    let mut points = Vec::new();
    for &[a, b] in &list.pairs {
        let (a, b) = (a as usize, b as usize);
        let (ra, rb) = (polygons.rounding(a), polygons.rounding(b));
        points.clear();
        polygon_polygon(polygons.core(a), ra, polygons.core(b), rb, &mut points);
        let (overlap, size) = (deepest(&points), ra.min(rb));
        if overlap > fraction * size {
            return Some(PolygonOverlap {
                pair: PolygonPair::Polygon,
                a,
                b,
                overlap,
                size,
            });
        }
    }
    for &[a, d] in &list.discs {
        let (a, d) = (a as usize, d as usize);
        let (ra, r) = (polygons.rounding(a), discs.radius[d]);
        let overlap =
            polygon_disc(polygons.core(a), ra, discs.pos[d], r).map_or(0.0, |c| c.overlap);
        let size = ra.min(r);
        if overlap > fraction * size {
            return Some(PolygonOverlap {
                pair: PolygonPair::Disc,
                a,
                b: d,
                overlap,
                size,
            });
        }
    }
    let (mut hits, mut out) = (Vec::new(), Vec::new());
    for &[a, k] in &list.walls {
        let a = a as usize;
        let ra = polygons.rounding(a);
        out.clear();
        polygon_walls(polygons.core(a), ra, set.prims(), &[k], &mut hits, &mut out);
        let overlap = out.iter().map(|(_, c)| c.overlap).fold(0.0, f64::max);
        if overlap > fraction * ra {
            let b = set.prims()[k as usize].wall as usize;
            return Some(PolygonOverlap {
                pair: PolygonPair::Wall,
                a,
                b,
                overlap,
                size: ra,
            });
        }
    }
    None
}
