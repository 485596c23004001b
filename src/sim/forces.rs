//! Forces at one instant: the neighbour list brought up to date, then every disc-disc pair,
//! every disc-wall contact, body forces and damping.
//!
//! Disc-disc pairs are evaluated on their own. On one thread each pair's force is added to its
//! discs as soon as it is known, in the list's order. On more, the pairs are evaluated in
//! parallel chunks, each writing its [`PairForce`] beside it, and then each disc gathers its
//! links' forces in increasing link order: the same additions in the same order, so the result
//! to the bit does not depend on the number of threads.

use super::contact::{Contact, LawInput, law};
use super::damping;
use super::error::SimError;
use super::neighbours::{Link, merged};
use super::polyline::{WallHit, keeps};
use super::world::{Body, Scratch, World};
use glam::DVec2;
use rayon::prelude::*;

/// What one disc-disc contact applies to `i` (and, opposite, to `j`).
#[derive(Clone, Copy, Debug, Default)]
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

/// Pairs per parallel task.
const CHUNK: usize = 512;

/// Everything a disc-disc pair reads.
struct PairInput<'a> {
    w: &'a World,
    margin: f64,
    beta: f64,
}

impl PairInput<'_> {
    /// The contact of `l` now (updating its history), or `None` when the pair does not touch;
    /// with it, whether it overlaps more than the run allows.
    #[inline(always)]
    fn pair(&self, l: &mut Link, bodies: &[Body]) -> Option<(PairForce, bool)> {
        let w = self.w;
        let (iu, ju) = (l.i as usize, l.j as usize);
        let (bi, bj) = (&bodies[iu], &bodies[ju]);
        let d = &w.discs;
        let (ri, rj) = (d.radius[iu], d.radius[ju]);
        let delta = bi.pos - bj.pos;
        // The same test as the detectors' `near_discs`.
        let reach = ri + rj + self.margin;
        let dist2 = delta.length_squared();
        if dist2 >= reach * reach {
            l.release();
            return None;
        }
        let dist = dist2.sqrt();
        let overlap = ri + rj - dist;
        let n = if dist > 0.0 {
            delta * (1.0 / dist)
        } else {
            DVec2::Y
        };
        let t = n.perp();
        let v_rel = (bi.vel - t * (bi.omega * ri)) - (bj.vel + t * (bj.omega * rj));
        let params = w
            .pairs
            .get(d.material[iu] as usize, d.material[ju] as usize);
        let inv_mass = d.inv_mass[iu] + d.inv_mass[ju];
        let out = law(&LawInput {
            params,
            model: w.settings.model,
            overlap,
            normal: n,
            v_rel,
            omega_rel: bi.omega - bj.omega,
            r_eff: if params.mu_roll > 0.0 {
                ri * rj / (ri + rj)
            } else {
                0.0
            },
            damp: l.damp,
            dt: w.settings.dt,
            ft: l.ft,
            mr: l.mr,
            onset: w.settings.onset,
            inv_mass,
            fn_old: l.fn_,
            beta: self.beta,
        });
        if out.frac == 0.0 {
            l.release();
            return None;
        }
        *l = Link {
            touching: true,
            ft: out.ft,
            mr: out.mr,
            fn_: out.fn_,
            ..*l
        };
        let force = PairForce {
            f: n * out.fn_ + t * out.ft_total,
            ti: -ri * out.ft_total + out.mr,
            tj: -rj * out.ft_total - out.mr,
        };
        Some((force, overlap > w.settings.max_overlap * ri.min(rj)))
    }

    /// Evaluates `links` into `out`; returns the index (within `links`) of the first pair that
    /// overlaps too deeply.
    fn run(&self, links: &mut [Link], out: &mut [PairForce]) -> Option<usize> {
        let bodies = &self.w.scratch.bodies;
        let mut deep = None;
        for (k, (l, o)) in links.iter_mut().zip(out.iter_mut()).enumerate() {
            if let Some((f, too_deep)) = self.pair(l, bodies) {
                *o = f;
                if too_deep && deep.is_none() {
                    deep = Some(k);
                }
            }
        }
        deep
    }
}

/// Adds the force of the pair `l` to its discs.
#[inline]
fn scatter(force: &mut [DVec2], torque: &mut [f64], l: &Link, o: &PairForce) {
    let (iu, ju) = (l.i as usize, l.j as usize);
    force[iu] += o.f;
    force[ju] -= o.f;
    torque[iu] += o.ti;
    torque[ju] += o.tj;
}

impl World {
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
        let margin = self.margin();
        let clock = self.timing.is_some().then(std::time::Instant::now);
        if self.settings.skin == 0.0 || self.neighbours.stale(margin) {
            // The parallel path's buffers follow the list: freed before the rebuild, so that
            // they never add to its peak (the old and the new list side by side).
            self.parallel_out = Vec::new();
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

    /// Every disc-disc pair of the list, then their sum into the discs in the list's order.
    /// On one thread each force is added as soon as it is known; on more, the forces are
    /// kept per pair and added afterwards in the same order: the same sums either way.
    fn disc_forces(&mut self, margin: f64) -> Result<(), SimError> {
        let mut links = std::mem::take(&mut self.neighbours.links);
        // The sums, taken out while the discs are read.
        let mut force = std::mem::take(&mut self.discs.force);
        let mut torque = std::mem::take(&mut self.discs.torque);
        let mut out = std::mem::take(&mut self.parallel_out);
        let input = PairInput {
            w: self,
            margin,
            beta: self.settings.damping.contact_stiffness(),
        };
        let bodies = &self.scratch.bodies;
        let deep = if rayon::current_num_threads() == 1 || links.len() < 2 * CHUNK {
            let mut deep = None;
            for (k, l) in links.iter_mut().enumerate() {
                if let Some((f, too_deep)) = input.pair(l, bodies) {
                    scatter(&mut force, &mut torque, l, &f);
                    if too_deep && deep.is_none() {
                        deep = Some(k);
                    }
                }
            }
            deep
        } else {
            out.resize(links.len(), PairForce::default());
            let deep = links
                .par_chunks_mut(CHUNK)
                .zip(out.par_chunks_mut(CHUNK))
                .enumerate()
                .filter_map(|(c, (l, o))| input.run(l, o).map(|k| c * CHUNK + k))
                .min();
            // Each disc gathers its links' forces in increasing link order: the additions the
            // one-thread loop makes, in the same order.
            let (incidence, starts) = self.neighbours.incidence(&links, force.len());
            (force.par_chunks_mut(CHUNK), torque.par_chunks_mut(CHUNK))
                .into_par_iter()
                .enumerate()
                .for_each(|(c, (force, torque))| {
                    for (local, (f, t)) in force.iter_mut().zip(torque.iter_mut()).enumerate() {
                        let i = c * CHUNK + local;
                        let entries = &incidence[starts[i] as usize..starts[i + 1] as usize];
                        for &e in entries {
                            let k = (e >> 1) as usize;
                            if !links[k].touching {
                                continue;
                            }
                            let o = &out[k];
                            if e & 1 == 0 {
                                *f += o.f;
                                *t += o.ti;
                            } else {
                                *f -= o.f;
                                *t += o.tj;
                            }
                        }
                    }
                });
            deep
        };
        self.parallel_out = out;
        self.discs.force = force;
        self.discs.torque = torque;
        let error = deep.and_then(|k| {
            let (iu, ju) = (links[k].i as usize, links[k].j as usize);
            let d = &self.discs;
            let overlap = d.radius[iu] + d.radius[ju] - d.pos[iu].distance(d.pos[ju]);
            self.too_deep(iu, overlap, d.radius[iu].min(d.radius[ju]))
        });
        self.neighbours.links = links;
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
                let hit = s.hits[h];
                if !keeps(&self.prims, &s.hits, &hit) {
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
                let v_rel = b.vel - t * (b.omega * r) - v_wall;
                let prev = history(&self.wall_contacts, &mut old, i, p)
                    .or_else(|| self.handed_over(i, p, &s.hits));
                let w = self.prims[pu].wall as usize;
                let params = self.pairs.get(
                    self.discs.material[iu] as usize,
                    self.walls[w].material as usize,
                );
                let damp = params.dashpot(self.discs.mass[iu]);
                let out = law(&LawInput {
                    params,
                    model: self.settings.model,
                    overlap,
                    normal: n,
                    v_rel,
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
