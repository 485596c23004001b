//! The world: discs, walls, contacts, and the time step that advances them.
//!
//! One step is velocity Verlet with rotation:
//!
//! 1. half kick and drift: `v += a dt/2`, `x += v dt` (and the same for spin);
//! 2. walls placed at the new time, contacts detected (NBS), forces evaluated at the new
//!    positions with velocities predicted to the new time (`v + a_old dt/2`), so the dashpot
//!    and the tangential spring see the velocity of the instant, not of half a step before;
//! 3. second half kick with the new forces.
//!
//! Forces are accumulated in a fixed order (contacts sorted by their pair), so the same world
//! gives the same result to the bit.

use super::contact::{Contact, LawInput, law};
use super::damping::{self, AutoState, Damping};
use super::detect::{Candidates, DetectInput, Nbs};
use super::discs::Discs;
use super::error::{Divergence, SimError};
use super::material::{Material, NormalModel, PairTable};
use super::polyline::{WallHit, keeps};
use super::walls::{PrimShape, Primitive, Wall, compile};
use glam::DVec2;
use std::ops::Range;

/// Run settings the core needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Gravity (m/s^2).
    pub gravity: DVec2,
    /// Time step (s).
    pub dt: f64,
    /// Normal force model.
    pub model: NormalModel,
    /// Treat contact onset and separation exactly over the step (see [`super::contact`]);
    /// false gives the naive velocity Verlet, for measurement.
    pub onset: bool,
    /// A run stops when an overlap exceeds this fraction of the smaller radius.
    pub max_overlap: f64,
    /// A run stops when a disc moves more than this fraction of its radius in one step.
    pub max_step_motion: f64,
    /// A run stops when a disc is faster than this (m/s).
    pub max_speed: f64,
    /// Damping beyond the contacts' dashpots.
    pub damping: Damping,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            gravity: DVec2::new(0.0, -9.81),
            dt: 0.0,
            model: NormalModel::Clamped,
            onset: true,
            max_overlap: 0.5,
            max_step_motion: 0.5,
            max_speed: f64::INFINITY,
            damping: Damping::None,
        }
    }
}

/// The contact `(i, j)` of the last step, if it existed. `contacts` is sorted by pair and the
/// pairs asked for come in increasing order, so `cursor` only moves forward: a merge, linear
/// in the number of contacts.
fn history(contacts: &[Contact], cursor: &mut usize, i: u32, j: u32) -> Option<Contact> {
    while *cursor < contacts.len() && (contacts[*cursor].i, contacts[*cursor].j) < (i, j) {
        *cursor += 1;
    }
    contacts
        .get(*cursor)
        .filter(|c| c.i == i && c.j == j)
        .copied()
}

/// Wall-clock time spent in each phase of the step, when measured (by the bench); not
/// measured at all otherwise.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PhaseTimes {
    /// Contact detection (NBS, walls placed).
    pub detection: std::time::Duration,
    /// Contact forces, body forces and damping.
    pub forces: std::time::Duration,
    /// The two kicks and the drift.
    pub integration: std::time::Duration,
}

/// Scratch buffers of the step, kept to avoid allocating in the loop.
#[derive(Clone, Debug, Default)]
struct Scratch {
    nbs: Nbs,
    cand: Candidates,
    pred_vel: Vec<DVec2>,
    pred_omega: Vec<f64>,

    disc_contacts: Vec<Contact>,
    wall_contacts: Vec<Contact>,
    hits: Vec<WallHit>,
    auto: AutoState,
}

/// Everything the simulation advances.
#[derive(Clone, Debug)]
pub struct World {
    /// The discs.
    pub discs: Discs,
    /// The walls as given.
    pub walls: Vec<Wall>,
    /// Their primitives, at the current time.
    pub prims: Vec<Primitive>,
    /// Primitives of each wall.
    pub wall_prims: Vec<Range<usize>>,
    /// Which primitives exist at the current time.
    pub active: Vec<bool>,
    /// Materials, by index.
    pub materials: Vec<Material>,
    /// Contact parameters of each pair of materials.
    pub pairs: PairTable,
    /// Settings.
    pub settings: Settings,
    /// Simulated time (s).
    pub time: f64,
    /// Steps done.
    pub steps: u64,
    /// Disc-disc contacts of the last evaluation, sorted by `(i, j)`.
    pub disc_contacts: Vec<Contact>,
    /// Disc-wall contacts of the last evaluation, sorted by `(disc, primitive)`.
    pub wall_contacts: Vec<Contact>,
    /// Resultant contact force on each wall at the last evaluation (N).
    pub wall_force: Vec<DVec2>,
    /// Time per phase, accumulated while `Some` (set it to `Some(default)` to measure).
    pub timing: Option<PhaseTimes>,
    prim_ref: Vec<PrimShape>,
    scratch: Scratch,
}

impl World {
    /// A world at time `time`, ready for [`World::step`]. `disc_contacts` and `wall_contacts`
    /// carry tangential history from a saved state (sorted by pair; empty for a fresh start).
    /// When `evaluated`, the discs' forces and torques are those of the last evaluation of a
    /// saved run and are kept, so the run continues exactly; otherwise they are evaluated.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        discs: Discs,
        walls: Vec<Wall>,
        materials: Vec<Material>,
        pairs: PairTable,
        settings: Settings,
        time: f64,
        disc_contacts: Vec<Contact>,
        wall_contacts: Vec<Contact>,
        evaluated: bool,
    ) -> Result<Self, SimError> {
        let (prims, wall_prims) = compile(&walls);
        let prim_ref = prims.iter().map(|p| p.shape).collect();
        let n_walls = walls.len();
        let mut w = Self {
            discs,
            active: vec![true; prims.len()],
            walls,
            prims,
            wall_prims,
            materials,
            pairs,
            settings,
            time,
            steps: 0,
            disc_contacts,
            wall_contacts,
            wall_force: vec![DVec2::ZERO; n_walls],
            timing: None,
            prim_ref,
            scratch: Scratch::default(),
        };
        if evaluated {
            w.place_walls();
            w.restore_contact_geometry();
        } else {
            w.scratch.pred_vel = w.discs.vel.clone();
            w.scratch.pred_omega = w.discs.omega.clone();
            w.evaluate()?;
        }
        Ok(w)
    }

    /// Recomputes what a saved state does not carry (normals, contact points, overlaps, wall
    /// forces) from the positions and the saved forces, so that a reopened state reports the
    /// same contacts and loads as the run it came from.
    fn restore_contact_geometry(&mut self) {
        let d = &self.discs;
        for c in &mut self.disc_contacts {
            let (i, j) = (c.i as usize, c.j as usize);
            let delta = d.pos[i] - d.pos[j];
            let dist = delta.length();
            c.normal = if dist > 0.0 { delta / dist } else { DVec2::Y };
            c.overlap = d.radius[i] + d.radius[j] - dist;
            c.point = d.pos[j] + c.normal * (d.radius[j] - 0.5 * c.overlap);
        }
        for c in &mut self.wall_contacts {
            let i = c.i as usize;
            let foot = self.prims[c.j as usize].shape.foot(d.pos[i]);
            c.normal = foot.normal;
            c.overlap = d.radius[i] - foot.distance;
            c.point = foot.point;
            let w = self.prims[c.j as usize].wall as usize;
            self.wall_force[w] -= c.normal * c.fn_ + c.normal.perp() * c.ft;
        }
    }

    /// Number of contacts now (disc-disc and disc-wall).
    pub fn contact_count(&self) -> usize {
        self.disc_contacts.len() + self.wall_contacts.len()
    }

    /// Energy stored in the contact springs (J): `kn delta^2 / 2` normal, `ft^2 / (2 kt)`
    /// tangential, `mr^2 / (2 kr)` rolling.
    pub fn elastic_energy(&self) -> f64 {
        let d = &self.discs;
        let spring = |c: &Contact, a: u16, b: u16, r_eff: f64| {
            let p = self.pairs.get(a as usize, b as usize);
            let mut e = 0.5 * p.kn * c.overlap.max(0.0).powi(2);
            if p.kt > 0.0 {
                e += 0.5 * c.ft * c.ft / p.kt;
            }
            let kr = p.kt * r_eff * r_eff;
            if kr > 0.0 {
                e += 0.5 * c.mr * c.mr / kr;
            }
            e
        };
        let discs: f64 = self
            .disc_contacts
            .iter()
            .map(|c| {
                let (i, j) = (c.i as usize, c.j as usize);
                let r_eff = d.radius[i] * d.radius[j] / (d.radius[i] + d.radius[j]);
                spring(c, d.material[i], d.material[j], r_eff)
            })
            .sum();
        let walls: f64 = self
            .wall_contacts
            .iter()
            .map(|c| {
                let i = c.i as usize;
                let w = self.prims[c.j as usize].wall as usize;
                spring(c, d.material[i], self.walls[w].material, d.radius[i])
            })
            .sum();
        discs + walls
    }

    /// Advances one time step.
    pub fn step(&mut self) -> Result<(), SimError> {
        let clock = self.timing.is_some().then(std::time::Instant::now);
        let dt = self.settings.dt;
        let h = 0.5 * dt;
        let d = &mut self.discs;
        let s = &mut self.scratch;
        s.pred_vel.resize(d.len(), DVec2::ZERO);
        s.pred_omega.resize(d.len(), 0.0);

        for i in 0..d.len() {
            if d.inv_mass[i] == 0.0 {
                s.pred_vel[i] = DVec2::ZERO;
                s.pred_omega[i] = 0.0;
                continue;
            }
            let a = d.force[i] * d.inv_mass[i];
            let alpha = d.torque[i] * d.inv_inertia[i];
            d.vel[i] += a * h;
            d.omega[i] += alpha * h;
            d.pos[i] += d.vel[i] * dt;
            d.angle[i] += d.omega[i] * dt;
            s.pred_vel[i] = d.vel[i] + a * h;
            s.pred_omega[i] = d.omega[i] + alpha * h;
        }
        self.time += dt;
        self.steps += 1;
        let drifted = clock.map(|c| c.elapsed());
        self.evaluate()?;
        let kick = self.timing.is_some().then(std::time::Instant::now);
        let d = &mut self.discs;
        for i in 0..d.len() {
            if d.inv_mass[i] > 0.0 {
                d.vel[i] += d.force[i] * (d.inv_mass[i] * h);
                d.omega[i] += d.torque[i] * (d.inv_inertia[i] * h);
            }
        }
        if let (Some(t), Some(a), Some(b)) = (&mut self.timing, drifted, kick) {
            t.integration += a + b.elapsed();
        }
        self.check_motion()
    }

    fn divergence(&self, disc: usize, reason: String) -> SimError {
        SimError::Diverged(Divergence {
            step: self.steps,
            time: self.time,
            disc,
            reason,
        })
    }

    fn check_motion(&self) -> Result<(), SimError> {
        let d = &self.discs;
        let s = &self.settings;
        for i in 0..d.len() {
            let speed = d.vel[i].length();
            if !(d.pos[i].is_finite() && speed.is_finite() && d.omega[i].is_finite()) {
                return Err(self.divergence(i, "position or velocity is not a number".into()));
            }
            if speed > s.max_speed {
                return Err(self.divergence(
                    i,
                    format!(
                        "speed {speed:.4e} m/s above the bound {:.4e} m/s",
                        s.max_speed
                    ),
                ));
            }
            if speed * s.dt > s.max_step_motion * d.radius[i] {
                return Err(self.divergence(
                    i,
                    format!(
                        "moves {:.3} of its radius in one step (bound {}): \
                         speed {speed:.4e} m/s, step {:.4e} s",
                        speed * s.dt / d.radius[i],
                        s.max_step_motion,
                        s.dt
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Places the walls at the current time and returns the fastest wall point speed bound.
    fn place_walls(&mut self) -> f64 {
        let t = self.time;
        let mut fastest: f64 = 0.0;
        for (w, wall) in self.walls.iter().enumerate() {
            let present = wall.is_present(t);
            let range = self.wall_prims[w].clone();
            for p in range {
                self.active[p] = present;
                if let Some(m) = &wall.motion {
                    self.prims[p].shape = self.prim_ref[p].placed(m, t);
                    if present && m.is_moving(t) {
                        let pts = match self.prims[p].shape {
                            PrimShape::Segment { a, b } => [a, b],
                            PrimShape::Arc {
                                center,
                                radius,
                                start,
                                ..
                            } => [center, center + DVec2::from_angle(start) * radius],
                            PrimShape::Plane { point, .. } => [point, point],
                        };
                        for x in pts {
                            fastest = fastest.max(m.velocity_at(x, t).length());
                        }
                        if let PrimShape::Arc { radius, .. } = self.prims[p].shape {
                            fastest = fastest.max(m.velocity.length() + m.omega.abs() * radius);
                        }
                    }
                }
            }
        }
        fastest
    }

    /// Velocity at `x` of the wall that primitive `p` belongs to.
    fn wall_velocity(&self, p: usize, x: DVec2) -> DVec2 {
        let w = self.prims[p].wall as usize;
        self.walls[w]
            .motion
            .as_ref()
            .map_or(DVec2::ZERO, |m| m.velocity_at(x, self.time))
    }

    /// Detects contacts and computes every force and torque at the current positions, using
    /// the predicted velocities of the scratch buffers.
    fn evaluate(&mut self) -> Result<(), SimError> {
        let wall_speed = self.place_walls();
        let dt = self.settings.dt;
        let vmax = self
            .scratch
            .pred_vel
            .iter()
            .map(|v| v.length_squared())
            .fold(0.0, f64::max)
            .sqrt();
        // A pair is a candidate when its gap can close within half a step (see `contact`).
        let rmax = self.discs.max_radius();
        let margin = 1.1 * (2.0 * vmax + wall_speed) * 0.5 * dt + 1e-9 * rmax;
        let clock = self.timing.is_some().then(std::time::Instant::now);
        let mut s = std::mem::take(&mut self.scratch);
        s.nbs.detect(
            &DetectInput {
                pos: &self.discs.pos,
                radius: &self.discs.radius,
                prims: &self.prims,
                active: &self.active,
                margin,
            },
            &mut s.cand,
        );
        let detected = clock.map(|c| c.elapsed());
        let result = self.forces(&mut s);
        self.scratch = s;
        if let (Some(t), Some(c), Some(d)) = (&mut self.timing, clock, detected) {
            t.detection += d;
            t.forces += c.elapsed() - d;
        }
        result
    }

    fn forces(&mut self, s: &mut Scratch) -> Result<(), SimError> {
        let g = self.settings.gravity;
        let d = &mut self.discs;
        for i in 0..d.len() {
            d.force[i] = if d.inv_mass[i] > 0.0 {
                g * d.mass[i]
            } else {
                DVec2::ZERO
            };
            d.torque[i] = 0.0;
        }
        for f in &mut self.wall_force {
            *f = DVec2::ZERO;
        }
        s.cand.discs.sort_unstable();
        s.cand.walls.sort_unstable();
        self.disc_forces(s)?;
        self.wall_forces(s)?;
        damping::apply(
            &self.settings.damping,
            &mut s.auto,
            &mut self.discs,
            &s.pred_vel,
            &s.pred_omega,
            self.settings.dt,
        );
        std::mem::swap(&mut self.disc_contacts, &mut s.disc_contacts);
        std::mem::swap(&mut self.wall_contacts, &mut s.wall_contacts);
        Ok(())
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

    fn disc_forces(&mut self, s: &mut Scratch) -> Result<(), SimError> {
        let beta = self.settings.damping.contact_stiffness();
        s.disc_contacts.clear();
        let mut old = 0usize;
        let dt = self.settings.dt;
        for &[i, j] in &s.cand.discs {
            let (iu, ju) = (i as usize, j as usize);
            let d = &self.discs;
            if d.inv_mass[iu] == 0.0 && d.inv_mass[ju] == 0.0 {
                continue;
            }
            let delta = d.pos[iu] - d.pos[ju];
            let dist = delta.length();
            let (ri, rj) = (d.radius[iu], d.radius[ju]);
            let overlap = ri + rj - dist;
            let n = if dist > 0.0 { delta / dist } else { DVec2::Y };
            let t = n.perp();
            let v_rel = (s.pred_vel[iu] - t * (s.pred_omega[iu] * ri))
                - (s.pred_vel[ju] + t * (s.pred_omega[ju] * rj));
            let prev = history(&self.disc_contacts, &mut old, i, j);
            let params = self
                .pairs
                .get(d.material[iu] as usize, d.material[ju] as usize);
            let damp = prev.map_or_else(
                || {
                    let m_eff = 1.0 / (d.inv_mass[iu] + d.inv_mass[ju]);
                    2.0 * params.zeta * (params.kn * m_eff).sqrt()
                },
                |c| c.damp,
            );
            let out = law(&LawInput {
                params,
                model: self.settings.model,
                overlap,
                normal: n,
                v_rel,
                omega_rel: s.pred_omega[iu] - s.pred_omega[ju],
                r_eff: ri * rj / (ri + rj),
                damp,
                dt,
                ft: prev.map_or(0.0, |c| c.ft),
                mr: prev.map_or(0.0, |c| c.mr),
                onset: self.settings.onset,
                inv_mass: d.inv_mass[iu] + d.inv_mass[ju],
                fn_old: prev.map_or(0.0, |c| c.fn_),
                beta,
            });
            if out.frac == 0.0 {
                continue;
            }
            if let Some(e) = self.too_deep(iu, overlap, ri.min(rj)) {
                return Err(e);
            }
            let f = n * out.fn_ + t * out.ft_total;
            let d = &mut self.discs;
            d.force[iu] += f;
            d.force[ju] -= f;
            d.torque[iu] += -ri * out.ft_total + out.mr;
            d.torque[ju] += -rj * out.ft_total - out.mr;
            s.disc_contacts.push(Contact {
                i,
                j,
                ft: out.ft,
                mr: out.mr,
                fn_: out.fn_,
                normal: n,
                point: d.pos[ju] + n * (rj - 0.5 * overlap),
                overlap,
                damp,
            });
        }
        Ok(())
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

    fn wall_forces(&mut self, s: &mut Scratch) -> Result<(), SimError> {
        let beta = self.settings.damping.contact_stiffness();
        s.wall_contacts.clear();
        let dt = self.settings.dt;
        let mut old = 0usize;
        let mut k = 0usize;
        while k < s.cand.walls.len() {
            let i = s.cand.walls[k][0];
            let iu = i as usize;
            s.hits.clear();
            while k < s.cand.walls.len() && s.cand.walls[k][0] == i {
                let p = s.cand.walls[k][1];
                s.hits.push(WallHit {
                    prim: p,
                    foot: self.prims[p as usize].shape.foot(self.discs.pos[iu]),
                });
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
                let v_rel = s.pred_vel[iu] - t * (s.pred_omega[iu] * r) - v_wall;
                let prev = history(&self.wall_contacts, &mut old, i, p)
                    .or_else(|| self.handed_over(i, p, &s.hits));
                let w = self.prims[pu].wall as usize;
                let params = self.pairs.get(
                    self.discs.material[iu] as usize,
                    self.walls[w].material as usize,
                );
                let damp = 2.0 * params.zeta * (params.kn * self.discs.mass[iu]).sqrt();
                let out = law(&LawInput {
                    params,
                    model: self.settings.model,
                    overlap,
                    normal: n,
                    v_rel,
                    omega_rel: s.pred_omega[iu],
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
