//! The polygons' contacts: each candidate pair of the polygons' list through the narrow
//! phase of rounded polygons (`crate::sim::polygon::narrow`, `walls`), then each contact
//! point through the discs' law (`crate::sim::laws::law`: the onset-aware normal force,
//! Coulomb friction with the incremental tangential spring, rolling resistance, Rayleigh's
//! contact dashpots), its force and torque applied at the point.
//!
//! The pass has two halves. First the contacts are made: the three lists (polygon-polygon,
//! polygon-disc, polygon-wall, each in its sorted order) are cut into parts, on rayon's
//! threads when there are several and the lists are long, and each part makes its pairs'
//! contacts in key order, from the positions and predicted velocities alone (nothing a part
//! writes is read by another). A part finds the last evaluation's history of its first pair by
//! a binary search, then by a merge as it goes, and each pair's points are found next to each
//! other in it. Then, on one thread, the parts' contacts are taken in order (the order of the
//! lists, whatever the cut) and their forces added to the bodies: the same additions in the
//! same order on any number of threads, so the bits do not depend on it.
//!
//! The dashpot of each of a pair's `N` points (those in overlap at the step) is
//! `2 zeta sqrt(kn m* / N)` (`crate::sim::polygon::dashpot`), and the law's inverse mass
//! `N / m*`: `N` equal springs on `m*` are one oscillator of stiffness `N kn`, whose damping
//! ratio is then `zeta` and whose implicit dashpot the law solves as for a disc. `m*` is the
//! translational effective mass (a wall: the polygon's mass).

use crate::sim::detect::contact::applied;
use crate::sim::detect::polygons::{PolygonContact, PolygonList, PolygonPair};
use crate::sim::error::{Divergence, SimError};
use crate::sim::laws::{LawInput, law};
use crate::sim::particles::Body;
use crate::sim::particles::material::{ContactParams, NormalModel};
use crate::sim::polygon::narrow::{polygon_disc, polygon_polygon};
use crate::sim::polygon::walls::polygon_walls;
use crate::sim::polygon::{PointContact, PointFeature, dashpot, shape::cross};
use crate::sim::walls::polyline::WallHit;
use crate::sim::world::World;
use rayon::prelude::*;

/// Fewest pairs listed (of the three lists together) for which the pass is cut into parts on
/// several threads: a pair costs some 1,000 instructions (its narrow phase and law), so a part
/// of a few hundred pairs is well above what handing it to another thread costs.
const PARALLEL_MIN: usize = 512;

/// The body on the other side of a polygon's contact.
#[derive(Clone, Copy, Debug)]
enum Partner {
    Polygon(usize),
    Disc(usize),
    Wall(usize),
}

/// What one pair's points share: the key's first parts, the effective mass, the rounding
/// radii.
#[derive(Clone, Copy, Debug)]
struct Pair {
    a: usize,
    partner: Partner,
    /// `1 / m*` of the pair (1/kg).
    inv_mass: f64,
    /// Contacts in overlap (the dashpot's count; 0 is taken as 1).
    points: usize,
    /// The two rounding (or disc) radii; a wall: the polygon's rounding twice.
    radii: (f64, f64),
}

impl Pair {
    /// Effective radius for rolling resistance (m); a wall's is the rounding radius.
    #[inline]
    fn r_eff(&self, wall: bool) -> f64 {
        let (ra, rb) = self.radii;
        if wall { ra } else { ra * rb / (ra + rb) }
    }
}

/// Which run of which list a part of the pass takes: `[lo, hi)`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord)]
enum Task {
    /// Polygon-polygon pairs.
    #[default]
    Pairs,
    /// Polygon-disc pairs.
    Discs,
    /// Polygon-primitive pairs (cut between polygons).
    Walls,
}

/// A run `[lo, hi)` of one of the polygons' three lists.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct Run {
    task: Task,
    lo: usize,
    hi: usize,
}

/// One part of the polygons' contact pass: the contacts it made (in key order), and its
/// scratch. On one thread a single part takes every run in turn.
#[derive(Clone, Debug, Default)]
pub(crate) struct PolygonPart {
    /// The contacts the part made, sorted by key.
    contacts: Vec<PolygonContact>,
    /// One pair's contact points.
    points: Vec<PointContact>,
    /// One polygon's wall contact points, with their primitives.
    wall_points: Vec<(u32, PointContact)>,
    /// One polygon's primitives listed with it.
    candidates: Vec<u32>,
    /// Scratch of the polyline joint rule.
    hits: Vec<WallHit>,
}

/// The order of the pair `(kind, a, b)` among the contacts' keys: the key's first three
/// parts in one integer (the variants of [`PolygonPair`] in their declared order, as the
/// key's derived order takes them).
#[inline(always)]
fn pair_order(kind: PolygonPair, a: u32, b: u32) -> u128 {
    ((kind as u128) << 64) | ((a as u128) << 32) | b as u128
}

/// [`pair_order`] of a contact.
#[inline(always)]
fn order_of(c: &PolygonContact) -> u128 {
    pair_order(c.pair, c.a, c.b)
}

/// The points `out` between two bodies found with the rounding grown by `slack` brought back
/// to the true rounding: the overlaps less `slack`, the points moved back by half of it.
/// Returns how many are in overlap (the dashpot's count).
fn unslack(out: &mut [PointContact], slack: f64) -> usize {
    let mut overlapping = 0;
    for c in out {
        c.overlap -= slack;
        c.point += c.normal * (0.5 * slack);
        overlapping += usize::from(c.overlap > 0.0);
    }
    overlapping
}

/// The list cut into at most `parts` runs of each of its three lists, in the lists' order
/// (polygon-polygon, polygon-disc, polygon-wall), the wall list cut between polygons.
fn cut(list: &PolygonList, parts: usize) -> Vec<Run> {
    let mut runs = Vec::with_capacity(3 * parts);
    for (task, len) in [
        (Task::Pairs, list.pairs.len()),
        (Task::Discs, list.discs.len()),
        (Task::Walls, list.walls.len()),
    ] {
        let mut lo = 0;
        for k in 1..=parts {
            let mut hi = len * k / parts;
            if task == Task::Walls {
                // A polygon's walls stay in one part: its dashpot counts its points on each.
                while hi > 0 && hi < len && list.walls[hi][0] == list.walls[hi - 1][0] {
                    hi += 1;
                }
            }
            if hi > lo {
                runs.push(Run { task, lo, hi });
                lo = hi;
            }
        }
    }
    runs
}

/// What every part of the pass reads.
struct Pass<'a> {
    world: &'a World,
    bodies: &'a [Body],
    list: &'a PolygonList,
    /// The last evaluation's contacts, sorted by key.
    old: &'a [PolygonContact],
    /// The rounding's growth for the narrow phase: the step's margin (m).
    slack: f64,
    dt: f64,
    model: NormalModel,
    onset: bool,
    /// Rayleigh's stiffness-proportional coefficient (s).
    beta: f64,
    max_overlap: f64,
    /// The parameters of every pair when the scene has one material.
    one_material: Option<&'a ContactParams>,
}

impl World {
    /// Every polygon contact's force, with the predicted velocities of the discs' `bodies`
    /// and of the polygons; the contacts of this evaluation replace the last one's.
    pub(in crate::sim) fn polygon_forces(&mut self, bodies: &[Body]) -> Result<(), SimError> {
        let mut st = std::mem::take(&mut self.poly);
        let listed = st.list.pairs.len() + st.list.discs.len() + st.list.walls.len();
        let threads = rayon::current_num_threads();
        let parts = if threads > 1 && listed >= PARALLEL_MIN {
            threads
        } else {
            1
        };
        let runs = cut(&st.list, parts);
        let mut work = std::mem::take(&mut st.parts);
        work.resize_with(if parts > 1 { runs.len() } else { 1 }, PolygonPart::default);
        let result = {
            let s = &self.settings;
            let pass = Pass {
                world: self,
                bodies,
                list: &st.list,
                old: &st.contacts,
                slack: st.margin,
                dt: s.dt,
                model: s.model,
                onset: s.onset,
                beta: s.damping.contact_stiffness(),
                max_overlap: s.max_overlap,
                one_material: (self.pairs.len() == 1).then(|| self.pairs.get(0, 0)),
            };
            if parts > 1 {
                // The first part's error, in the lists' order, as on one thread.
                let results: Vec<_> = (work.par_iter_mut().zip(&runs))
                    .map(|(p, r)| {
                        p.contacts.clear();
                        pass.run(p, *r)
                    })
                    .collect();
                results.into_iter().collect::<Result<(), SimError>>()
            } else {
                let one = &mut work[0];
                one.contacts.clear();
                runs.iter().try_for_each(|r| pass.run(one, *r))
            }
        };
        if result.is_ok() {
            for p in &work {
                self.apply_polygon_contacts(&p.contacts, bodies);
            }
            if let [one] = &mut work[..] {
                std::mem::swap(&mut st.contacts, &mut one.contacts);
            } else {
                st.contacts.clear();
                for p in &work {
                    st.contacts.extend_from_slice(&p.contacts);
                }
            }
        }
        st.parts = work;
        self.poly = st;
        result
    }

    /// The forces and torques of `contacts` added to their bodies (and the walls' loads), in
    /// their order.
    fn apply_polygon_contacts(&mut self, contacts: &[PolygonContact], bodies: &[Body]) {
        let p = &mut self.polygons;
        for c in contacts {
            let f = applied(c.normal, c.normal_force, c.ft_total);
            let a = c.a as usize;
            p.force[a] += f;
            p.torque[a] += cross(c.point - p.pos[a], f) + c.mr;
            let b = c.b as usize;
            match c.pair {
                PolygonPair::Polygon => {
                    p.force[b] -= f;
                    p.torque[b] += -cross(c.point - p.pos[b], f) - c.mr;
                }
                PolygonPair::Disc => {
                    self.discs.force[b] -= f;
                    self.discs.torque[b] += -bodies[b].radius * c.ft_total - c.mr;
                }
                PolygonPair::Wall => {
                    let wall = self.walls.prims()[b].wall as usize;
                    self.wall_force[wall] -= f;
                }
            }
        }
    }

    /// The divergence of polygon `i` for `reason` (numbered after the discs, as the
    /// particles are in the broad phase).
    pub(in crate::sim) fn polygon_divergence(&self, i: usize, reason: String) -> SimError {
        SimError::Diverged(Divergence {
            step: self.steps,
            time: self.time,
            disc: self.discs.len() + i,
            polygon: Some(i),
            reason,
        })
    }
}

impl Pass<'_> {
    /// The contacts of `run`, appended to `part`'s.
    fn run(&self, part: &mut PolygonPart, run: Run) -> Result<(), SimError> {
        let (lo, hi) = (run.lo, run.hi);
        match run.task {
            Task::Pairs => self.polygon_pairs(part, &self.list.pairs[lo..hi]),
            Task::Discs => self.disc_pairs(part, &self.list.discs[lo..hi]),
            Task::Walls => self.wall_pairs(part, &self.list.walls[lo..hi]),
        }
    }

    /// Where the history of pairs from `(kind, a, b)` on begins in the last contacts.
    fn start(&self, kind: PolygonPair, a: u32, b: u32) -> usize {
        let from = pair_order(kind, a, b);
        self.old.partition_point(|c| order_of(c) < from)
    }

    /// The polygon-polygon pairs of `pairs`.
    fn polygon_pairs(&self, part: &mut PolygonPart, pairs: &[[u32; 2]]) -> Result<(), SimError> {
        let Some(&[a0, b0]) = pairs.first() else {
            return Ok(());
        };
        let mut cursor = self.start(PolygonPair::Polygon, a0, b0);
        let p = &self.world.polygons;
        let mut points = std::mem::take(&mut part.points);
        let mut result = Ok(());
        for &[a, b] in pairs {
            let (a, b) = (a as usize, b as usize);
            if p.is_fixed(a) && p.is_fixed(b) {
                continue;
            }
            let (ra, rb) = (p.cores.rounding(a), p.cores.rounding(b));
            points.clear();
            polygon_polygon(p.core(a), ra + self.slack, p.core(b), rb, &mut points);
            if points.is_empty() {
                continue;
            }
            let overlapping = unslack(&mut points, self.slack);
            let pair = Pair {
                a,
                partner: Partner::Polygon(b),
                inv_mass: p.inv_mass[a] + p.inv_mass[b],
                points: overlapping,
                radii: (ra, rb),
            };
            result = self.pair_points(pair, &points, &[], &mut cursor, &mut part.contacts);
            if result.is_err() {
                break;
            }
        }
        part.points = points;
        result
    }

    /// The polygon-disc pairs of `pairs`.
    fn disc_pairs(&self, part: &mut PolygonPart, pairs: &[[u32; 2]]) -> Result<(), SimError> {
        let Some(&[a0, d0]) = pairs.first() else {
            return Ok(());
        };
        let mut cursor = self.start(PolygonPair::Disc, a0, d0);
        let (p, discs) = (&self.world.polygons, &self.world.discs);
        for &[a, d] in pairs {
            let (a, d) = (a as usize, d as usize);
            if p.is_fixed(a) && discs.is_fixed(d) {
                continue;
            }
            let (ra, r) = (p.cores.rounding(a), discs.radius[d]);
            let Some(mut c) = polygon_disc(p.core(a), ra + self.slack, self.bodies[d].pos, r)
            else {
                continue;
            };
            let overlapping = unslack(std::slice::from_mut(&mut c), self.slack);
            let pair = Pair {
                a,
                partner: Partner::Disc(d),
                inv_mass: p.inv_mass[a] + discs.inv_mass[d],
                points: overlapping,
                radii: (ra, r),
            };
            self.pair_points(pair, &[c], &[], &mut cursor, &mut part.contacts)?;
        }
        Ok(())
    }

    /// The polygon-primitive pairs of `walls` (whole polygons' runs), polygon by polygon.
    fn wall_pairs(&self, part: &mut PolygonPart, walls: &[[u32; 2]]) -> Result<(), SimError> {
        let Some(&[a0, _]) = walls.first() else {
            return Ok(());
        };
        let mut cursor = self.start(PolygonPair::Wall, a0, 0);
        let mut k = 0;
        while k < walls.len() {
            let a = walls[k][0];
            part.candidates.clear();
            while k < walls.len() && walls[k][0] == a {
                part.candidates.push(walls[k][1]);
                k += 1;
            }
            let a = a as usize;
            if self.world.polygons.is_fixed(a) {
                continue;
            }
            self.polygon_on_walls(part, a, &mut cursor)?;
        }
        Ok(())
    }

    /// Polygon `a` against the primitives of `part.candidates`: its points sorted by
    /// `(primitive, feature)`, each primitive's as one pair, the dashpot's count over its
    /// wall.
    fn polygon_on_walls(
        &self,
        part: &mut PolygonPart,
        a: usize,
        cursor: &mut usize,
    ) -> Result<(), SimError> {
        let w = self.world;
        let ra = w.polygons.cores.rounding(a);
        part.wall_points.clear();
        let prims = w.walls.prims();
        part.candidates.retain(|&k| w.walls.active()[k as usize]);
        polygon_walls(
            w.polygons.core(a),
            ra + self.slack,
            prims,
            &part.candidates,
            &mut part.hits,
            &mut part.wall_points,
        );
        for (_, c) in &mut part.wall_points {
            c.overlap -= self.slack;
        }
        part.wall_points.sort_by_key(|(k, c)| (*k, c.feature));
        let wall_points = &part.wall_points;
        let wall_of = |k: u32| prims[k as usize].wall;
        let mut j = 0;
        while j < wall_points.len() {
            let k = wall_points[j].0;
            let end = j + wall_points[j..].iter().take_while(|(q, _)| *q == k).count();
            // Points in overlap on this primitive's wall: the dashpot's count.
            let wall = wall_of(k);
            let points = wall_points
                .iter()
                .filter(|(q, c)| wall_of(*q) == wall && c.overlap > 0.0)
                .count();
            part.points.clear();
            part.points
                .extend(wall_points[j..end].iter().map(|(_, c)| *c));
            let pair = Pair {
                a,
                partner: Partner::Wall(k as usize),
                inv_mass: w.polygons.inv_mass[a],
                points,
                radii: (ra, ra),
            };
            self.pair_points(pair, &part.points, wall_points, cursor, &mut part.contacts)?;
            j = end;
        }
        Ok(())
    }

    /// The law at each of one pair's `points` (sorted by feature), the history found from the
    /// last evaluation (`cursor` into it), the contacts appended to `out`.
    fn pair_points(
        &self,
        pair: Pair,
        points: &[PointContact],
        wall_points: &[(u32, PointContact)],
        cursor: &mut usize,
        out: &mut Vec<PolygonContact>,
    ) -> Result<(), SimError> {
        if points.is_empty() {
            return Ok(());
        }
        let w = self.world;
        let n_points = pair.points.max(1);
        let a = pair.a;
        let (kind, b) = match pair.partner {
            Partner::Polygon(q) => (PolygonPair::Polygon, q),
            Partner::Disc(d) => (PolygonPair::Disc, d),
            Partner::Wall(k) => (PolygonPair::Wall, k),
        };
        let params = match self.one_material {
            Some(p) => p,
            None => {
                let mat_b = match pair.partner {
                    Partner::Polygon(q) => w.polygons.material[q],
                    Partner::Disc(d) => w.discs.material[d],
                    Partner::Wall(k) => w.walls.wall_of(k).material,
                };
                w.pairs.get(w.polygons.material[a] as usize, mat_b as usize)
            }
        };
        let m_eff = 1.0 / pair.inv_mass;
        let damp = dashpot(params.zeta, params.kn, m_eff, n_points);
        // Read by the law only for rolling resistance: the division is saved without it.
        let r_eff = if params.mu_roll > 0.0 {
            pair.r_eff(kind == PolygonPair::Wall)
        } else {
            0.0
        };
        let size = pair.radii.0.min(pair.radii.1);
        // The pair's history is one run of the last contacts: the cursor brought to it once,
        // then moved along it by feature.
        let order = pair_order(kind, a as u32, b as u32);
        let old = self.old;
        while *cursor < old.len() && order_of(&old[*cursor]) < order {
            *cursor += 1;
        }
        let pa = w.polygons.pos[a];
        let omega_a = w.polygons.pred_omega[a];
        for c in points {
            while *cursor < old.len()
                && order_of(&old[*cursor]) == order
                && old[*cursor].feature < c.feature
            {
                *cursor += 1;
            }
            let prev = old
                .get(*cursor)
                .filter(|x| order_of(x) == order && x.feature == c.feature);
            let handed;
            let prev = match prev {
                Some(p) => Some(p),
                None if kind == PolygonPair::Wall => {
                    handed = self.vertex_handed_over(wall_points, a, b, c.feature);
                    handed.as_ref()
                }
                None => None,
            };
            let (ft, mr, normal_force_old) =
                prev.map_or((0.0, 0.0, 0.0), |p| (p.ft, p.mr, p.normal_force));
            let va = w.polygons.pred_vel[a] + omega_a * (c.point - pa).perp();
            let (vb, omega_b) = match pair.partner {
                Partner::Polygon(q) => (
                    w.polygons.pred_velocity_at(q, c.point),
                    w.polygons.pred_omega[q],
                ),
                Partner::Disc(d) => {
                    // The disc's side at its own surface, lever `r` along the normal, as the
                    // discs' law takes it (against a wall and another disc alike).
                    let body = &self.bodies[d];
                    let lever = c.normal * body.radius;
                    (body.vel + body.omega * lever.perp(), body.omega)
                }
                Partner::Wall(k) => (w.walls.velocity_at(k, c.point, w.time), 0.0),
            };
            let (n, dv) = (c.normal, va - vb);
            let law_out = law(&LawInput {
                params,
                model: self.model,
                overlap: c.overlap,
                vn: dv.dot(n),
                vt: dv.dot(n.perp()),
                omega_rel: omega_a - omega_b,
                r_eff,
                damp,
                dt: self.dt,
                ft,
                mr,
                onset: self.onset,
                inv_mass: n_points as f64 * pair.inv_mass,
                normal_force_old,
                beta: self.beta,
            });
            if law_out.frac == 0.0 {
                continue;
            }
            if c.overlap > self.max_overlap * size {
                return Err(w.polygon_divergence(
                    a,
                    format!(
                        "overlap {:.4e} m is {:.3} of the rounding radius (bound {})",
                        c.overlap,
                        c.overlap / size,
                        self.max_overlap
                    ),
                ));
            }
            out.push(PolygonContact {
                pair: kind,
                a: a as u32,
                b: b as u32,
                feature: c.feature,
                ft: law_out.ft,
                ft_total: law_out.ft_total,
                mr: law_out.mr,
                normal_force: law_out.normal_force,
                normal: n,
                point: c.point,
                overlap: c.overlap,
            });
        }
        Ok(())
    }

    /// The history of a rounded vertex of polygon `a` that has just moved onto primitive `k`
    /// from a neighbouring segment of the same polyline (sliding along a linearised curve
    /// must not lose its friction at each joint), as the discs' wall contacts hand it over.
    fn vertex_handed_over(
        &self,
        wall_points: &[(u32, PointContact)],
        a: usize,
        k: usize,
        feature: PointFeature,
    ) -> Option<PolygonContact> {
        if !matches!(feature, PointFeature::Vertex(_)) {
            return None;
        }
        let prim = &self.world.walls.prims()[k];
        let a = a as u32;
        let start = self
            .old
            .partition_point(|c| (c.pair, c.a) < (PolygonPair::Wall, a));
        self.old[start..]
            .iter()
            .take_while(|c| c.pair == PolygonPair::Wall && c.a == a)
            .find(|c| {
                c.feature == feature
                    && (prim.prev == Some(c.b) || prim.next == Some(c.b))
                    && !wall_points
                        .iter()
                        .any(|(q, p)| *q == c.b && p.feature == feature && p.overlap > 0.0)
            })
            .copied()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The packed order of the pairs is the order of the keys' first three parts.
    #[test]
    fn pair_order_is_the_keys_order() {
        let kinds = [PolygonPair::Polygon, PolygonPair::Disc, PolygonPair::Wall];
        let values = [0u32, 1, 7, 65_535, 65_536, u32::MAX - 1, u32::MAX];
        let mut keys = Vec::new();
        for &k in &kinds {
            for &a in &values {
                for &b in &values {
                    keys.push((k, a, b));
                }
            }
        }
        for x in &keys {
            for y in &keys {
                assert_eq!(
                    x.cmp(y),
                    pair_order(x.0, x.1, x.2).cmp(&pair_order(y.0, y.1, y.2)),
                    "{x:?} {y:?}"
                );
            }
        }
    }

    /// The cut covers each list once, in order, and never splits a polygon's walls.
    #[test]
    fn cut_covers_the_lists_in_order() {
        let mut list = PolygonList::default();
        list.pairs = (0..10).map(|i| [i, i + 1]).collect();
        list.discs = vec![[0, 3]];
        list.walls = vec![[0, 1], [0, 2], [0, 3], [1, 0], [2, 0], [2, 1], [2, 2]];
        for parts in 1..5 {
            let out = cut(&list, parts);
            let mut next = [0usize; 3];
            let mut last = Task::Pairs;
            for p in &out {
                let t = p.task as usize;
                assert!(p.task >= last, "{parts}: lists in order");
                last = p.task;
                assert_eq!(p.lo, next[t], "{parts}: runs follow each other");
                assert!(p.hi > p.lo);
                next[t] = p.hi;
                if p.task == Task::Walls && p.hi < list.walls.len() {
                    assert_ne!(list.walls[p.hi][0], list.walls[p.hi - 1][0]);
                }
            }
            assert_eq!(next, [10, 1, 7], "{parts}: every pair once");
        }
    }
}
