//! Forces at one instant: the neighbour list brought up to date, then every disc-disc pair,
//! every disc-wall contact, body forces and damping.
//!
//! Disc-disc pairs are evaluated on their own, by the kernel the scene needs: four pairs at a
//! time in the common case ([`lanes`]), the scalar law otherwise. On one thread each pair's
//! force is added to its discs as soon as it is known, in the list's order. On more, the list
//! is cut at disc boundaries and each thread adds its part's forces ([`split`]): the same
//! additions in the same order for every disc, so the result to the bit does not depend on the
//! number of threads.

mod lane;
mod lanes;
pub(crate) mod split;

use super::contact::{Contact, LawInput, law};
use super::damping;
use super::error::SimError;
use super::material::{ContactParams, NormalModel, PairTable};
use super::neighbours::{Link, NearPart, merged};
use super::polyline::{WallHit, keeps};
use super::world::{Body, Scratch, World};
use glam::DVec2;

/// What one disc-disc contact applies to `i` (and, opposite, to `j`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct PairForce {
    /// Force on `i` (N).
    f: DVec2,
    /// Torque on `i` (N m).
    ti: f64,
    /// Torque on `j` (N m).
    tj: f64,
}

/// The contact `(i, j)` of the last step, if it existed (`contacts` sorted by pair, pairs
/// asked for in increasing order).
fn history(contacts: &[Contact], cursor: &mut usize, i: u32, j: u32) -> Option<Contact> {
    merged(contacts, cursor, (i, j), |c| (c.i, c.j)).copied()
}

/// Below this many pairs the loop stays on one thread.
const PARALLEL_MIN: usize = 1024;

/// Everything a disc-disc pair reads: the loop's invariants, copied out of the world so that
/// the loop keeps them in registers.
struct PairInput<'a> {
    bodies: &'a [Body],
    material: &'a [u16],
    pairs: &'a PairTable,
    /// True when the scene has one material: `first` then serves every pair.
    one_material: bool,
    /// The parameters of the first material with itself.
    first: ContactParams,
    model: NormalModel,
    onset: bool,
    dt: f64,
    margin: f64,
    beta: f64,
    max_overlap: f64,
    /// The lanes take AVX2 ([`crate::sim::cpu::use_avx2`]).
    avx2: bool,
}

/// The per-disc arrays of the pair loop, all of one length, so that one bounds check of a
/// link's discs covers them all.
struct View<'a> {
    bodies: &'a [Body],
    material: &'a [u16],
}

impl<'a> PairInput<'a> {
    fn new(w: &'a World, margin: f64) -> Self {
        let s = &w.settings;
        Self {
            bodies: &w.scratch.bodies,
            material: &w.discs.material,
            pairs: &w.pairs,
            one_material: w.pairs.len() == 1,
            first: w.pairs.first(),
            model: s.model,
            onset: s.onset,
            dt: s.dt,
            margin,
            beta: s.damping.contact_stiffness(),
            max_overlap: s.max_overlap,
            avx2: crate::sim::cpu::use_avx2(),
        }
    }

    /// The per-disc arrays, cut to the bodies' length (taken in the loop's own function, so
    /// that the compiler sees the lengths equal).
    #[inline(always)]
    fn view(&self) -> View<'a> {
        let n = self.bodies.len();
        View {
            bodies: self.bodies,
            material: &self.material[..n],
        }
    }

    /// True for the common case that the kernel with `PLAIN` serves: one material, the
    /// onset treatment on, no stiffness-proportional damping.
    fn plain(&self) -> bool {
        self.one_material && self.onset && self.beta == 0.0
    }

    /// The contact of `l` now (updating its history), or `None` when the pair does not touch;
    /// with it, whether it overlaps more than the run allows. `ROLL` false leaves rolling
    /// resistance out (no pair of the scene has any).
    #[inline(always)]
    fn pair<const ROLL: bool, const PLAIN: bool>(
        &self,
        v: &View,
        l: &mut Link,
    ) -> Option<(PairForce, bool)> {
        let (iu, ju) = (l.i as usize, l.j as usize);
        let (bi, bj) = (&v.bodies[iu], &v.bodies[ju]);
        let (ri, rj) = (bi.radius, bj.radius);
        let delta = bi.pos - bj.pos;
        // The same test as the detectors' `near_discs`.
        let reach = ri + rj + self.margin;
        let dist2 = delta.length_squared();
        if dist2 >= reach * reach {
            l.release();
            return None;
        }
        let dist = dist2.sqrt();
        if dist > 0.0 {
            self.touch::<ROLL, PLAIN>(v, l, dist, delta * (1.0 / dist))
        } else {
            self.coincident::<ROLL, PLAIN>(v, l)
        }
    }

    /// Two discs whose centres coincide: any normal will do; +y, as the detectors take.
    #[cold]
    #[inline(never)]
    fn coincident<const ROLL: bool, const PLAIN: bool>(
        &self,
        v: &View,
        l: &mut Link,
    ) -> Option<(PairForce, bool)> {
        self.touch::<ROLL, PLAIN>(v, l, 0.0, DVec2::Y)
    }

    /// [`Self::pair`] for two discs within reach, `dist` apart along the unit normal `n`.
    #[inline(always)]
    fn touch<const ROLL: bool, const PLAIN: bool>(
        &self,
        v: &View,
        l: &mut Link,
        dist: f64,
        n: DVec2,
    ) -> Option<(PairForce, bool)> {
        let (iu, ju) = (l.i as usize, l.j as usize);
        let (bi, bj) = (&v.bodies[iu], &v.bodies[ju]);
        let (ri, rj) = (bi.radius, bj.radius);
        let overlap = ri + rj - dist;
        let t = n.perp();
        // The spins move the contact points along `t` only.
        let dv = bi.vel - bj.vel;
        // With PLAIN there is one material.
        let params = if PLAIN || self.one_material {
            &self.first
        } else {
            self.pairs
                .get(v.material[iu] as usize, v.material[ju] as usize)
        };
        let out = law(&LawInput {
            params,
            model: self.model,
            overlap,
            vn: dv.dot(n),
            vt: dv.dot(t) - (bi.omega * ri + bj.omega * rj),
            omega_rel: if ROLL { bi.omega - bj.omega } else { 0.0 },
            r_eff: if ROLL { ri * rj / (ri + rj) } else { 0.0 },
            damp: l.damp,
            dt: self.dt,
            ft: l.ft,
            mr: l.mr,
            onset: PLAIN || self.onset,
            inv_mass: bi.inv_mass + bj.inv_mass,
            fn_old: l.fn_,
            beta: if PLAIN { 0.0 } else { self.beta },
        });
        if out.frac == 0.0 {
            l.release();
            return None;
        }
        l.touching = true;
        l.ft = out.ft;
        l.fn_ = out.fn_;
        let f = n * out.fn_ + t * out.ft_total;
        let force = if ROLL {
            l.mr = out.mr;
            PairForce {
                f,
                ti: -ri * out.ft_total + out.mr,
                tj: -rj * out.ft_total - out.mr,
            }
        } else {
            PairForce {
                f,
                ti: -ri * out.ft_total,
                tj: -rj * out.ft_total,
            }
        };
        let smaller = if ri < rj { ri } else { rj };
        Some((force, overlap > self.max_overlap * smaller))
    }

    /// Evaluates `links` with the scalar kernel, calling `emit(k, link, force)` for each pair
    /// `k` in contact, in the order of the links; returns whether some pair overlaps too
    /// deeply.
    #[inline(always)]
    fn run_scalar<const ROLL: bool, const PLAIN: bool>(
        &self,
        links: &mut [Link],
        mut emit: impl FnMut(usize, &Link, &PairForce),
    ) -> bool {
        let v = self.view();
        let mut deep = false;
        for (k, l) in links.iter_mut().enumerate() {
            if let Some((o, too_deep)) = self.pair::<ROLL, PLAIN>(&v, l) {
                emit(k, l, &o);
                deep |= too_deep;
            }
        }
        deep
    }

    /// True when the scene takes the four-lane kernel ([`lanes`]), which evaluates the links
    /// of the near list only ([`crate::sim::neighbours::Near`]).
    fn lanes_kernel(&self) -> bool {
        !self.pairs.rolling() && self.plain()
    }

    /// Evaluates `links` with the kernel for this scene (see [`Self::run_scalar`]). The
    /// four-lane kernel evaluates the near links of `near`, after sifting them from `links`
    /// anew when `sift` gives a cutoff; the scalar kernels evaluate every link.
    fn run(
        &self,
        links: &mut [Link],
        near: &mut NearPart,
        sift: Option<f64>,
        emit: impl FnMut(usize, &Link, &PairForce),
    ) -> bool {
        if self.lanes_kernel() {
            return self.run_lanes(links, near, sift, emit);
        }
        match (self.pairs.rolling(), self.plain()) {
            (false, _) => self.run_scalar::<false, false>(links, emit),
            (true, true) => self.run_scalar::<true, true>(links, emit),
            (true, false) => self.run_scalar::<true, false>(links, emit),
        }
    }
}

impl World {
    /// The contact parameters of disc `i` on primitive `p` (of its wall's material).
    pub(crate) fn wall_params(&self, i: usize, p: usize) -> &ContactParams {
        let wall = &self.walls[self.prims[p].wall as usize];
        self.pairs
            .get(self.discs.material[i] as usize, wall.material as usize)
    }

    /// Velocity at `x` of the wall that primitive `p` belongs to.
    fn wall_velocity(&self, p: usize, x: DVec2) -> DVec2 {
        let w = self.prims[p].wall as usize;
        self.walls[w]
            .motion
            .as_ref()
            .map_or(DVec2::ZERO, |m| m.velocity_at(x, self.time))
    }

    /// Brings the neighbour list up to date and computes every force and torque at the
    /// current positions, using the predicted velocities of the scratch buffers.
    pub(crate) fn evaluate(&mut self) -> Result<(), SimError> {
        let speed = self.place_walls();
        let dt = self.settings.dt;
        self.neighbours.wall_travel += 1.1 * speed.max(self.scratch.wall_speed) * dt;
        self.scratch.wall_speed = speed;
        if !self.neighbours.valid {
            self.scratch.max_radius = self.discs.max_radius();
        }
        let margin = self.margin();
        let clock = self.timing.is_some().then(std::time::Instant::now);
        if self.settings.skin == 0.0 || self.neighbours.stale(margin) {
            self.rebuild_neighbours(margin);
        }
        let detected = clock.map(|c| c.elapsed());
        self.contact_cache = std::sync::OnceLock::new();
        let result = self.forces(margin);
        if let (Some(t), Some(c), Some(d)) = (&mut self.timing, clock, detected) {
            t.detection += d;
            t.forces += c.elapsed() - d;
        }
        result
    }

    fn forces(&mut self, margin: f64) -> Result<(), SimError> {
        // The drift (or the world's construction) has set the body forces.
        for f in &mut self.wall_force {
            *f = DVec2::ZERO;
        }
        self.disc_forces(margin)?;
        let mut s = std::mem::take(&mut self.scratch);
        let listed = std::mem::take(&mut self.neighbours.walls);
        let walls = self.wall_forces(&mut s, &listed, margin);
        self.neighbours.walls = listed;
        if walls.is_ok() {
            damping::apply(
                &self.settings.damping,
                &mut s.auto,
                &mut self.discs,
                &s.bodies,
                self.settings.dt,
            );
            std::mem::swap(&mut self.wall_contacts, &mut s.wall_contacts);
        }
        self.scratch = s;
        walls
    }

    fn too_deep(&self, i: usize, overlap: f64, r: f64) -> Option<SimError> {
        (overlap > self.settings.max_overlap * r).then(|| {
            self.divergence(
                i,
                format!(
                    "overlap {overlap:.4e} m is {:.3} of the radius (bound {})",
                    overlap / r,
                    self.settings.max_overlap
                ),
            )
        })
    }

    /// Every disc-disc pair of the list, their forces added to the discs in the list's order:
    /// on one thread as each is known, on more as [`split`] shares the list.
    fn disc_forces(&mut self, margin: f64) -> Result<(), SimError> {
        let mut links = std::mem::take(&mut self.neighbours.links);
        // The sums, taken out while the discs are read.
        let mut force = std::mem::take(&mut self.discs.force);
        let mut torque = std::mem::take(&mut self.discs.torque);
        let mut split = std::mem::take(&mut self.split);
        let mut near = std::mem::take(&mut self.neighbours.near);
        let input = PairInput::new(self, margin);
        let threads = rayon::current_num_threads();
        let parts = if threads == 1 || links.len() < PARALLEL_MIN {
            1
        } else {
            threads
        };
        let builds = self.neighbours.builds;
        if parts > 1 {
            split.prepare(&links, force.len(), parts, builds);
        }
        let sift = (input.lanes_kernel() && near.stale(margin, builds, parts))
            .then(|| near.next_cutoff(margin, self.settings.skin));
        if let Some(cutoff) = sift {
            near.sift(&mut links, cutoff, builds, split.bases(parts));
        }
        near.lists.resize_with(parts, NearPart::default);
        let deep = if parts == 1 {
            // One length for both, so that one bounds check of a disc covers both.
            let n = force.len();
            let (force, torque) = (&mut force[..], &mut torque[..n]);
            input.run(&mut links, &mut near.lists[0], sift, |_, l, o| {
                let (iu, ju) = (l.i as usize, l.j as usize);
                force[iu] += o.f;
                force[ju] -= o.f;
                torque[iu] += o.ti;
                torque[ju] += o.tj;
            })
        } else {
            split.run(
                &input,
                &mut links,
                &mut near.lists,
                sift,
                &mut force,
                &mut torque,
            )
        };
        self.split = split;
        self.discs.force = force;
        self.discs.torque = torque;
        // The first pair of the list that overlaps too deeply.
        let error = deep
            .then(|| {
                let d = &self.discs;
                near.touching(&links).find_map(|l| {
                    let (iu, ju) = (l.i as usize, l.j as usize);
                    let overlap = d.radius[iu] + d.radius[ju] - d.pos[iu].distance(d.pos[ju]);
                    self.too_deep(iu, overlap, d.radius[iu].min(d.radius[ju]))
                })
            })
            .flatten();
        self.neighbours.links = links;
        self.neighbours.near = near;
        error.map_or(Ok(()), Err)
    }

    /// Tangential history for a new wall contact of disc `i` on primitive `p`: the contact it
    /// continues, if it just moved over from a neighbouring segment of the same polyline
    /// (rolling along a linearised curve must not lose its friction at each joint).
    fn handed_over(&self, i: u32, p: u32, hits: &[WallHit]) -> Option<Contact> {
        let prim = &self.prims[p as usize];
        let start = self.wall_contacts.partition_point(|c| c.i < i);
        self.wall_contacts[start..]
            .iter()
            .take_while(|c| c.i == i)
            .find(|c| {
                (prim.prev == Some(c.j) || prim.next == Some(c.j))
                    && !hits
                        .iter()
                        .any(|h| h.prim == c.j && keeps(&self.prims, hits, h))
            })
            .copied()
    }

    fn wall_forces(
        &mut self,
        s: &mut Scratch,
        listed: &[[u32; 2]],
        margin: f64,
    ) -> Result<(), SimError> {
        let beta = self.settings.damping.contact_stiffness();
        s.wall_contacts.clear();
        let dt = self.settings.dt;
        let mut old = 0usize;
        let mut k = 0usize;
        while k < listed.len() {
            let i = listed[k][0];
            let iu = i as usize;
            s.hits.clear();
            let reach = self.discs.radius[iu] + margin;
            while k < listed.len() && listed[k][0] == i {
                let p = listed[k][1];
                let foot = self.prims[p as usize].shape.foot(self.discs.pos[iu]);
                // The same test as the detectors' `near_wall`.
                if foot.distance < reach {
                    s.hits.push(WallHit { prim: p, foot });
                }
                k += 1;
            }
            if self.discs.inv_mass[iu] == 0.0 {
                continue;
            }
            for h in 0..s.hits.len() {
                // Read in place, field by field, as the hit was written just above (a copy
                // of the whole reads it across those writes, which stalls).
                let hit = &s.hits[h];
                if !keeps(&self.prims, &s.hits, hit) {
                    continue;
                }
                let p = hit.prim;
                let pu = p as usize;
                let r = self.discs.radius[iu];
                let overlap = r - hit.foot.distance;
                let n = hit.foot.normal;
                let t = n.perp();
                let v_wall = self.wall_velocity(pu, hit.foot.point);
                let b = s.bodies[iu];
                let dv = b.vel - v_wall;
                let prev = history(&self.wall_contacts, &mut old, i, p)
                    .or_else(|| self.handed_over(i, p, &s.hits));
                let w = self.prims[pu].wall as usize;
                let params = self.wall_params(iu, pu);
                // A constant of the pair, carried by its history (`World::new` sets it in a
                // saved state's).
                let damp = prev.map_or_else(|| params.dashpot(self.discs.mass[iu]), |c| c.damp);
                let out = law(&LawInput {
                    params,
                    model: self.settings.model,
                    overlap,
                    vn: dv.dot(n),
                    vt: dv.dot(t) - b.omega * r,
                    omega_rel: b.omega,
                    r_eff: r,
                    damp,
                    dt,
                    ft: prev.map_or(0.0, |c| c.ft),
                    mr: prev.map_or(0.0, |c| c.mr),
                    onset: self.settings.onset,
                    inv_mass: self.discs.inv_mass[iu],
                    fn_old: prev.map_or(0.0, |c| c.fn_),
                    beta,
                });
                if out.frac == 0.0 {
                    continue;
                }
                if let Some(e) = self.too_deep(iu, overlap, r) {
                    return Err(e);
                }
                let f = n * out.fn_ + t * out.ft_total;
                self.discs.force[iu] += f;
                self.discs.torque[iu] += -r * out.ft_total + out.mr;
                self.wall_force[w] -= f;
                s.wall_contacts.push(Contact {
                    i,
                    j: p,
                    ft: out.ft,
                    mr: out.mr,
                    fn_: out.fn_,
                    normal: n,
                    point: hit.foot.point,
                    overlap,
                    damp,
                });
            }
        }
        Ok(())
    }
}
