//! The world: discs, walls, contacts, and the time step that advances them.
//!
//! One step is velocity Verlet with rotation:
//!
//! 1. half kick and drift: `v += a dt/2`, `x += v dt` (and the same for spin);
//! 2. walls placed at the new time, the neighbour list rebuilt if it may miss a pair
//!    ([`super::neighbours`]), forces evaluated at the new positions with velocities predicted
//!    to the new time (`v + a_old dt/2`), so the dashpot and the tangential spring see the
//!    velocity of the instant, not of half a step before ([`super::forces`]);
//! 3. second half kick with the new forces.
//!
//! The loops over discs and over pairs run on rayon's threads. Each pair's force is computed
//! on its own and the forces are summed into the discs in one fixed order (pairs sorted by
//! `(i, j)`), so the result is the same to the bit whatever the number of threads.

use super::contact::Contact;
use super::damping::{AutoState, Damping};
use super::detect::DetectInput;
use super::discs::Discs;
use super::error::{Divergence, SimError};
use super::forces::split::Split;
use super::integrate;
use super::material::{Material, NormalModel, PairTable};
use super::neighbours::{Broad, Neighbours};
use super::polyline::WallHit;
use super::walls::{PrimShape, Primitive, Wall, compile};
use glam::DVec2;
use std::ops::Range;
use std::sync::OnceLock;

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
    /// Neighbour-list skin (m): pairs within `skin` plus the step's margin are listed, and the
    /// list is rebuilt when a disc may have crossed half of it. Zero rebuilds every step (plain
    /// per-step detection).
    pub skin: f64,
    /// Broad phase that builds the list.
    pub broad: Broad,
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
            skin: 0.0,
            broad: Broad::Nbs,
        }
    }
}

/// Wall-clock time spent in each phase of the step, when measured (by the bench); not
/// measured at all otherwise.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PhaseTimes {
    /// Contact detection: the rebuilds of the neighbour list.
    pub detection: std::time::Duration,
    /// Contact forces, body forces and damping.
    pub forces: std::time::Duration,
    /// The two kicks and the drift.
    pub integration: std::time::Duration,
}

/// What the contact loop reads of a disc: the position and the velocities predicted to the
/// instant of the evaluation, with the radius and the inverse mass beside them (the material
/// it reads from [`Discs`]). One cache line, its halves `pos, vel` and `omega, radius,
/// inv_mass` each one 256-bit load for the pair loop's lanes.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(64))]
pub struct Body {
    /// Centre (m).
    pub pos: DVec2,
    /// Predicted velocity (m/s).
    pub vel: DVec2,
    /// Predicted angular velocity (rad/s).
    pub omega: f64,
    /// Radius (m).
    pub radius: f64,
    /// Inverse mass (1/kg), zero for a fixed disc.
    pub inv_mass: f64,
    /// Zero: the eighth f64 of the line, read with the three before it.
    pub(crate) _pad: f64,
}

/// Scratch buffers of the step, kept to avoid allocating in the loop.
#[derive(Clone, Debug, Default)]
pub(crate) struct Scratch {
    /// The discs as the contact loop reads them.
    pub(crate) bodies: Vec<Body>,
    /// Largest predicted speed (m/s).
    pub(crate) vmax_pred: f64,
    /// Fastest wall point at the last evaluation (m/s).
    pub(crate) wall_speed: f64,
    /// The largest radius (m), taken anew whenever the list is out of date (which any change
    /// to the discs makes it).
    pub(crate) max_radius: f64,
    pub(crate) wall_contacts: Vec<Contact>,
    pub(crate) hits: Vec<WallHit>,
    pub(crate) auto: AutoState,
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
    /// The neighbour list, with the disc-disc contacts and their history.
    pub neighbours: Neighbours,
    /// Disc-wall contacts of the last evaluation, sorted by `(disc, primitive)`.
    pub wall_contacts: Vec<Contact>,
    /// Resultant contact force on each wall at the last evaluation (N).
    pub wall_force: Vec<DVec2>,
    /// Time per phase, accumulated while `Some` (set it to `Some(default)` to measure).
    pub timing: Option<PhaseTimes>,
    pub(crate) prim_ref: Vec<PrimShape>,
    pub(crate) scratch: Scratch,
    /// False when no disc turns and no contact can make a torque (no friction, no rolling
    /// resistance): the step then leaves rotation alone.
    pub(crate) spin: bool,
    /// How the pair loop shares the list among threads.
    pub(crate) split: Split,
    /// The disc-disc contacts as records, made when first asked for after an evaluation.
    pub(crate) contact_cache: OnceLock<Vec<Contact>>,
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
            neighbours: Neighbours::default(),
            wall_contacts,
            wall_force: vec![DVec2::ZERO; n_walls],
            timing: None,
            prim_ref,
            scratch: Scratch::default(),
            spin: false,
            split: Split::default(),
            contact_cache: OnceLock::new(),
        };
        // The evaluation takes a lasting wall contact's dashpot from its history: that of its
        // disc and wall now, whatever the saved state holds.
        let mut contacts = std::mem::take(&mut w.wall_contacts);
        for c in &mut contacts {
            let (i, p) = (c.i as usize, c.j as usize);
            if p < w.prims.len() && i < w.discs.len() {
                c.damp = w.wall_params(i, p).dashpot(w.discs.mass[i]);
            }
        }
        w.wall_contacts = contacts;
        w.spin = !w.pairs.torque_free() || w.discs.omega.iter().any(|&o| o != 0.0);
        w.fill_bodies();
        w.scratch.vmax_pred = w
            .discs
            .vel
            .iter()
            .map(|v| v.length_squared())
            .fold(0.0, f64::max)
            .sqrt();
        w.scratch.wall_speed = w.place_walls();
        w.scratch.max_radius = w.discs.max_radius();
        let margin = w.margin();
        w.rebuild_neighbours(margin);
        w.neighbours.restore(&disc_contacts);
        if evaluated {
            w.restore_contact_geometry();
        } else {
            integrate::reset_forces(&mut w.discs, w.settings.gravity);
            w.evaluate()?;
        }
        Ok(w)
    }

    /// The bodies of the contact loop, with the velocities as they are (no prediction).
    fn fill_bodies(&mut self) {
        let d = &self.discs;
        self.scratch.bodies = (0..d.len())
            .map(|i| Body {
                pos: d.pos[i],
                vel: d.vel[i],
                omega: d.omega[i],
                radius: d.radius[i],
                inv_mass: d.inv_mass[i],
                _pad: 0.0,
            })
            .collect();
    }

    /// Gap below which a pair must be checked this step: what the fastest disc and wall can
    /// close within half a step (see [`super::contact`]), with a tenth spare.
    pub(crate) fn margin(&self) -> f64 {
        let h = 0.5 * self.settings.dt;
        1.1 * (2.0 * self.scratch.vmax_pred + self.scratch.wall_speed) * h
            + 1e-9 * self.scratch.max_radius
    }

    /// What the detectors read of the world now: the discs, the primitives and which of them
    /// are present, with the candidate gap `margin`.
    pub fn detect_input(&self, margin: f64) -> DetectInput<'_> {
        DetectInput {
            pos: &self.discs.pos,
            radius: &self.discs.radius,
            prims: &self.prims,
            active: &self.active,
            margin,
        }
    }

    /// Rebuilds the neighbour list for this step's `margin`.
    pub(crate) fn rebuild_neighbours(&mut self, margin: f64) {
        // Taken out while the world is read.
        let mut neighbours = std::mem::take(&mut self.neighbours);
        let (d, pairs) = (&self.discs, &self.pairs);
        neighbours.rebuild(
            &self.detect_input(margin),
            self.settings.skin,
            self.settings.broad,
            |i, j| {
                let (i, j) = (i as usize, j as usize);
                (d.inv_mass[i] > 0.0 || d.inv_mass[j] > 0.0).then(|| pair_damp(d, pairs, i, j))
            },
        );
        self.neighbours = neighbours;
    }

    /// Marks the neighbour list out of date: call after moving discs or changing walls by hand.
    pub fn invalidate_neighbours(&mut self) {
        self.neighbours.valid = false;
    }

    /// Disc-disc contacts of the last evaluation, sorted by `(i, j)`.
    pub fn disc_contacts(&self) -> &[Contact] {
        self.contact_cache.get_or_init(|| {
            let d = &self.discs;
            self.neighbours
                .touching()
                .map(|l| {
                    let (i, j) = (l.i as usize, l.j as usize);
                    let delta = d.pos[i] - d.pos[j];
                    let dist = delta.length();
                    // As the contact loop computes it.
                    let normal = if dist > 0.0 {
                        delta * (1.0 / dist)
                    } else {
                        DVec2::Y
                    };
                    let overlap = d.radius[i] + d.radius[j] - dist;
                    Contact {
                        i: l.i,
                        j: l.j,
                        ft: l.ft,
                        mr: l.mr,
                        fn_: l.fn_,
                        normal,
                        point: d.pos[j] + normal * (d.radius[j] - 0.5 * overlap),
                        overlap,
                        damp: l.damp,
                    }
                })
                .collect()
        })
    }

    /// Recomputes what a saved state does not carry (normals, contact points, overlaps, wall
    /// forces) from the positions and the saved forces, so that a reopened state reports the
    /// same contacts and loads as the run it came from.
    fn restore_contact_geometry(&mut self) {
        let d = &self.discs;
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
        self.neighbours.touching().count() + self.wall_contacts.len()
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
            .disc_contacts()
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
        self.advance(1)
    }

    /// Advances `steps` time steps: the same run, to the bit, as as many calls of
    /// [`Self::step`], with the kick of each step and the drift of the next in one pass over
    /// the discs. A divergence gives the error that `step` gives; the discs not at fault may
    /// then have been drifted into the next step.
    pub fn advance(&mut self, steps: u64) -> Result<(), SimError> {
        if steps == 0 {
            return Ok(());
        }
        let s = &self.settings;
        let bounds = integrate::Bounds::new(s.max_speed, s.max_step_motion, s.dt);
        let mut kick = None;
        for _ in 0..steps {
            let clock = self.timing.is_some().then(std::time::Instant::now);
            let s = &self.settings;
            let d = &mut self.discs;
            let drifted = integrate::drift(
                d,
                &mut self.scratch.bodies,
                s.gravity,
                s.dt,
                self.spin,
                kick,
            );
            if let Some(i) = drifted.fault {
                return Err(self.motion_error(i));
            }
            // The drift moved each disc by its half-step velocity times dt. Where the largest
            // move passes `max_step_motion` of the largest radius, some disc broke the bound of
            // its own: stop here, before the detection lists every pair within that reach (a
            // pile under a gravity of 1e10 would list them all, gigabytes, in its first step).
            if drifted.drift2.sqrt() * s.dt > s.max_step_motion * self.scratch.max_radius
                && let Some(i) = (0..d.len()).find(|&i| integrate::fault(d, i, &bounds).is_some())
            {
                return Err(self.motion_error(i));
            }
            self.scratch.vmax_pred = drifted.pred2.sqrt();
            self.neighbours.moved(drifted.drift2.sqrt() * s.dt);
            self.time += s.dt;
            self.steps += 1;
            self.time_integration(clock);
            self.evaluate()?;
            kick = Some(&bounds);
        }
        let clock = self.timing.is_some().then(std::time::Instant::now);
        let bad = integrate::kick(&mut self.discs, self.settings.dt, &bounds, self.spin);
        self.time_integration(clock);
        if bad {
            let first = (0..self.discs.len())
                .find(|&i| integrate::fault(&self.discs, i, &bounds).is_some())
                .expect("a disc at fault");
            return Err(self.motion_error(first));
        }
        Ok(())
    }

    /// Adds the time since `clock` to the integration's.
    fn time_integration(&mut self, clock: Option<std::time::Instant>) {
        if let (Some(t), Some(c)) = (&mut self.timing, clock) {
            t.integration += c.elapsed();
        }
    }

    pub(crate) fn divergence(&self, disc: usize, reason: String) -> SimError {
        SimError::Diverged(Divergence {
            step: self.steps,
            time: self.time,
            disc,
            reason,
        })
    }

    /// The divergence of disc `i`, at fault after a kick.
    fn motion_error(&self, i: usize) -> SimError {
        let (d, s) = (&self.discs, &self.settings);
        let bounds = integrate::Bounds::new(s.max_speed, s.max_step_motion, s.dt);
        let speed = d.vel[i].length();
        let reason = match integrate::fault(d, i, &bounds) {
            Some(integrate::Fault::NotANumber) | None => {
                "position or velocity is not a number".into()
            }
            Some(integrate::Fault::TooFast) => format!(
                "speed {speed:.4e} m/s above the bound {:.4e} m/s",
                s.max_speed
            ),
            Some(integrate::Fault::TooFar) => format!(
                "moves {:.3} of its radius in one step (bound {}): \
                 speed {speed:.4e} m/s, step {:.4e} s",
                speed * s.dt / d.radius[i],
                s.max_step_motion,
                s.dt
            ),
        };
        self.divergence(i, reason)
    }

    /// Places the walls at the current time and returns the fastest wall point speed bound.
    /// A wall that appears or goes marks the neighbour list out of date.
    pub(crate) fn place_walls(&mut self) -> f64 {
        let t = self.time;
        let mut fastest: f64 = 0.0;
        for (w, wall) in self.walls.iter().enumerate() {
            let present = wall.is_present(t);
            let range = self.wall_prims[w].clone();
            for p in range {
                if self.active[p] != present {
                    self.active[p] = present;
                    self.neighbours.valid = false;
                }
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
}

/// Dashpot coefficient `2 zeta sqrt(kn m*)` of discs `i` and `j`.
fn pair_damp(d: &Discs, pairs: &PairTable, i: usize, j: usize) -> f64 {
    let p = pairs.get(d.material[i] as usize, d.material[j] as usize);
    p.dashpot(1.0 / (d.inv_mass[i] + d.inv_mass[j]))
}
