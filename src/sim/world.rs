//! The world: discs, walls, the Verlet list and the contacts, with what keeps them whole.
//!
//! The step that advances it is in [`crate::sim`]'s `step.rs`; a world is made by a
//! [`WorldBuilder`].

use crate::sim::detect::contact::{Contact, PairGeometry};
use crate::sim::detect::polygons::{PolygonContact, PolygonList, PolygonPair, PolygonState};
use crate::sim::detect::{Broad, DetectInput, Neighbours};
use crate::sim::forces::split::Split;
use crate::sim::laws::damping::{AutoState, Damping};
use crate::sim::particles::Body;
use crate::sim::particles::discs::Discs;
use crate::sim::particles::material::{ContactParams, Material, NormalModel, PairTable};
use crate::sim::particles::polygons::Polygons;
use crate::sim::simd::{Avx2, Kernel};
use crate::sim::walls::polyline::WallHit;
use crate::sim::walls::{Primitive, Wall, WallSet};
use glam::DVec2;
use std::ops::Range;
use std::sync::OnceLock;

pub use crate::sim::builder::{SavedState, WorldBuilder};

/// Run settings the core needs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Gravity (m/s^2).
    pub gravity: DVec2,
    /// Time step (s).
    pub dt: f64,
    /// Normal force model.
    pub model: NormalModel,
    /// Treat contact onset and separation exactly over the step (see [`crate::sim::laws`]);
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
    /// Contact detection: the rebuilds of the Verlet list.
    pub detection: std::time::Duration,
    /// Contact forces, body forces and damping.
    pub forces: std::time::Duration,
    /// The two kicks and the drift.
    pub integration: std::time::Duration,
}

/// Scratch buffers of the step, kept to avoid allocating in the loop.
#[derive(Clone, Debug, Default)]
pub(in crate::sim) struct Scratch {
    /// The discs as the contact loop reads them.
    pub(in crate::sim) bodies: Vec<Body>,
    /// Largest predicted speed (m/s).
    pub(in crate::sim) vmax_pred: f64,
    /// Fastest wall point at the last evaluation (m/s).
    pub(in crate::sim) wall_speed: f64,
    /// The largest radius (m), taken anew whenever the list is out of date (which any change
    /// to the discs makes it).
    pub(in crate::sim) max_radius: f64,
    /// The disc-wall contacts being made by the evaluation.
    pub(in crate::sim) wall_contacts: Vec<Contact>,
    /// One disc's wall hits, for the polyline joint rule.
    pub(in crate::sim) hits: Vec<WallHit>,
    /// The adaptive damping's servo.
    pub(in crate::sim) auto: AutoState,
    /// Each wall's contact impulse, `sum F dt` over the steps since the last
    /// [`World::reset_wall_impulse`] (N s): summed inside the step, so that a run can go in
    /// long stretches and a probe still sees every step's load.
    pub(in crate::sim) wall_impulse: Vec<DVec2>,
}

/// Everything the simulation advances. Made by a [`WorldBuilder`]; its state is read through
/// methods and changed only by those that keep it whole (the Verlet list, the bodies of the
/// pair loop and the walls' primitives follow the discs and the walls).
#[derive(Clone, Debug)]
pub struct World {
    pub(in crate::sim) discs: Discs,
    /// The polygons (none in a disc-only scene, which then pays nothing for them).
    pub(in crate::sim) polygons: Polygons,
    /// The polygons' list and contacts.
    pub(in crate::sim) poly: PolygonState,
    pub(in crate::sim) walls: WallSet,
    pub(in crate::sim) materials: Vec<Material>,
    pub(in crate::sim) pairs: PairTable,
    pub(in crate::sim) settings: Settings,
    /// Simulated time (s).
    pub(in crate::sim) time: f64,
    /// Steps done.
    pub(in crate::sim) steps: u64,
    /// The Verlet list, with the disc-disc contacts and their history.
    pub(in crate::sim) neighbours: Neighbours,
    /// Disc-wall contacts of the last evaluation, sorted by `(disc, primitive)`.
    pub(in crate::sim) wall_contacts: Vec<Contact>,
    /// Resultant contact force on each wall at the last evaluation (N).
    pub(in crate::sim) wall_force: Vec<DVec2>,
    /// Time per phase, accumulated while `Some` (set it to `Some(default)` to measure).
    pub timing: Option<PhaseTimes>,
    pub(in crate::sim) scratch: Scratch,
    /// False when no disc turns and no contact can make a torque (no friction, no rolling
    /// resistance): the step then leaves rotation alone.
    pub(in crate::sim) spin: bool,
    /// How the pair loop shares the list among threads.
    pub(in crate::sim) split: Split,
    /// The AVX2 token where the kernels take AVX2 ([`Kernel`]).
    pub(in crate::sim) avx2: Option<Avx2>,
    /// True when the last evaluation's pair loop took the four-lane kernel.
    pub(in crate::sim) lanes_ran: bool,
    /// The disc-disc contacts as records, made when first asked for after an evaluation.
    pub(in crate::sim) contact_cache: OnceLock<Vec<Contact>>,
}

impl World {
    /// The discs.
    pub fn discs(&self) -> &Discs {
        &self.discs
    }

    /// Changes the discs by hand (moves them, sets their velocities...), then marks the Verlet
    /// list out of date and takes anew what the step keeps of them. The forces are left as
    /// they are: the next step's drift starts from them.
    ///
    /// # Panics
    /// If the edit leaves the per-disc vectors of different lengths (add discs with
    /// [`Discs::push`]).
    pub fn edit_discs(&mut self, edit: impl FnOnce(&mut Discs)) {
        edit(&mut self.discs);
        assert!(
            self.discs.is_consistent(),
            "one entry per disc in every vector"
        );
        self.invalidate_neighbours();
        self.spin = !self.pairs.torque_free() || self.discs.omega.iter().any(|&o| o != 0.0);
        self.scratch.max_radius = self.discs.max_radius();
    }

    /// The polygons.
    pub fn polygons(&self) -> &Polygons {
        &self.polygons
    }

    /// Changes the polygons by hand (moves, turns them, sets their velocities...), then
    /// places their cores anew and marks the lists out of date.
    ///
    /// # Panics
    /// If the edit leaves the per-polygon vectors of different lengths (add polygons with
    /// [`Polygons::push`]).
    pub fn edit_polygons(&mut self, edit: impl FnOnce(&mut Polygons)) {
        edit(&mut self.polygons);
        assert!(
            self.polygons.is_consistent(),
            "one entry per polygon in every vector"
        );
        self.polygons.place();
        self.invalidate_neighbours();
    }

    /// The polygons' contacts of the last evaluation (polygon-polygon, then polygon-disc,
    /// then polygon-wall), sorted by [`PolygonContact::key`].
    pub fn polygon_contacts(&self) -> &[PolygonContact] {
        &self.poly.contacts
    }

    /// The polygons' Verlet list.
    pub fn polygon_list(&self) -> &PolygonList {
        self.poly.list()
    }

    /// The walls as given.
    pub fn walls(&self) -> &[Wall] {
        self.walls.walls()
    }

    /// The walls' primitives at the current time.
    pub fn prims(&self) -> &[Primitive] {
        self.walls.prims()
    }

    /// The primitives of each wall.
    pub fn wall_prims(&self) -> &[Range<usize>] {
        self.walls.ranges()
    }

    /// Which primitives exist at the current time.
    pub fn active(&self) -> &[bool] {
        self.walls.active()
    }

    /// The materials, by index.
    pub fn materials(&self) -> &[Material] {
        &self.materials
    }

    /// The contact parameters of each pair of materials.
    pub fn pairs(&self) -> &PairTable {
        &self.pairs
    }

    /// The run's settings.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// Sets gravity for the steps to come (m/s^2): an incline tilted during a run, a shaken
    /// box. The next drift sets the body forces from it.
    pub fn set_gravity(&mut self, gravity: DVec2) {
        self.settings.gravity = gravity;
    }

    /// Sets the damping scheme for the steps to come.
    pub fn set_damping(&mut self, damping: Damping) {
        self.settings.damping = damping;
    }

    /// Sets which kernels the hot loops take (the bits are the same either way).
    pub fn set_kernel(&mut self, kernel: Kernel) {
        self.avx2 = kernel.avx2();
    }

    /// True when the hot loops take AVX2 (the [`Kernel`] asked for it and the processor has
    /// it).
    pub fn uses_avx2(&self) -> bool {
        self.avx2.is_some()
    }

    /// Simulated time (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Steps done.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The Verlet list, with the disc-disc contacts and their history.
    pub fn neighbours(&self) -> &Neighbours {
        &self.neighbours
    }

    /// True when the pair loop took the four-lane kernel at the last evaluation (one
    /// material, the onset treatment, no Rayleigh stiffness part, no rolling resistance).
    pub fn lanes_ran(&self) -> bool {
        self.lanes_ran
    }

    /// Disc-wall contacts of the last evaluation, sorted by `(disc, primitive)`.
    pub fn wall_contacts(&self) -> &[Contact] {
        &self.wall_contacts
    }

    /// Resultant contact force on each wall at the last evaluation (N).
    pub fn wall_force(&self) -> &[DVec2] {
        &self.wall_force
    }

    /// Each wall's contact impulse, `sum F dt` over every step since the world was made or
    /// [`Self::reset_wall_impulse`] was called (N s); empty before the first step.
    pub fn wall_impulse(&self) -> &[DVec2] {
        &self.scratch.wall_impulse
    }

    /// Starts the walls' impulses ([`Self::wall_impulse`]) from zero.
    pub fn reset_wall_impulse(&mut self) {
        self.scratch.wall_impulse.clear();
    }

    /// The bodies of the contact loop, with the velocities as they are (no prediction).
    pub(in crate::sim) fn fill_bodies(&mut self) {
        let d = &self.discs;
        self.scratch.bodies = (0..d.len()).map(|i| Body::at_rest_of(d, i)).collect();
    }

    /// Gap below which a pair must be checked this step: what the fastest disc and wall can
    /// close within half a step (see [`crate::sim::laws`]), with a tenth spare.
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
            prims: self.walls.prims(),
            active: self.walls.active(),
            margin,
        }
    }

    /// Rebuilds the Verlet list for this step's `margin`.
    pub(in crate::sim) fn rebuild_neighbours(&mut self, margin: f64) {
        // Taken out while the world is read.
        let mut neighbours = std::mem::take(&mut self.neighbours);
        let (d, pairs) = (&self.discs, &self.pairs);
        // Up to a largest diameter where the discs move fast.
        let skin = neighbours.skin_for(self.settings.skin, 2.0 * self.scratch.max_radius);
        neighbours.rebuild(
            &self.detect_input(margin),
            skin,
            self.settings.broad,
            |i, j| {
                let (i, j) = (i as usize, j as usize);
                (d.inv_mass[i] > 0.0 || d.inv_mass[j] > 0.0).then(|| pair_damp(d, pairs, i, j))
            },
        );
        self.neighbours = neighbours;
    }

    /// Builds the Verlet list with the setting's skin alone (`true`), or with the skin adapted
    /// to the discs' motion (`false`, the default; [`Neighbours::skin_for`]). The bits of a
    /// run are the same either way; only its cost changes.
    pub fn set_fixed_skin(&mut self, fixed: bool) {
        self.neighbours.fixed_skin = fixed;
    }

    /// Sets the Verlet list's skin (m; the setting, the floor of the adapted skin) and marks
    /// the list out of date. The bits of the run are the same whatever the skin.
    pub fn set_skin(&mut self, skin: f64) {
        self.settings.skin = skin.max(0.0);
        self.neighbours.valid = false;
    }

    /// The skin of the Verlet list's last build (m).
    pub fn list_skin(&self) -> f64 {
        self.neighbours.skin
    }

    /// Marks the Verlet list out of date: the next step rebuilds it.
    pub fn invalidate_neighbours(&mut self) {
        self.neighbours.valid = false;
        self.poly.list.valid = false;
    }

    /// The contact parameters of disc `i` on primitive `p` (of its wall's material).
    pub(in crate::sim) fn wall_params(&self, i: usize, p: usize) -> &ContactParams {
        let wall = self.walls.wall_of(p);
        self.pairs
            .get(self.discs.material[i] as usize, wall.material as usize)
    }

    /// Disc-disc contacts of the last evaluation, sorted by `(i, j)`.
    pub fn disc_contacts(&self) -> &[Contact] {
        self.contact_cache.get_or_init(|| {
            let d = &self.discs;
            self.neighbours
                .touching()
                .map(|l| {
                    let (i, j) = (l.i as usize, l.j as usize);
                    let g = PairGeometry::discs(d.pos[i], d.radius[i], d.pos[j], d.radius[j]);
                    let normal = g.normal();
                    Contact {
                        i: l.i,
                        j: l.j,
                        ft: l.ft,
                        ft_total: l.ft,
                        mr: l.mr,
                        normal_force: l.normal_force,
                        normal,
                        point: d.pos[j] + normal * (d.radius[j] - 0.5 * g.overlap),
                        overlap: g.overlap,
                        damp: l.damp,
                    }
                })
                .collect()
        })
    }

    /// Recomputes what a saved state does not carry (normals, contact points, overlaps, wall
    /// loads) from the positions and the saved forces, so that a reopened state reports the
    /// same contacts and loads as the run it came from: each wall's load is the sum of its
    /// contacts' [`Contact::force`], as the evaluation applies it.
    pub(in crate::sim) fn restore_contact_geometry(&mut self) {
        let d = &self.discs;
        for c in &mut self.wall_contacts {
            let i = c.i as usize;
            let prim = &self.walls.prims()[c.j as usize];
            let foot = prim.shape.foot(d.pos[i]);
            c.normal = foot.normal;
            c.overlap = d.radius[i] - foot.distance;
            c.point = foot.point;
            self.wall_force[prim.wall as usize] -= c.force();
        }
        self.restore_polygon_wall_loads();
    }

    /// Number of contacts now (disc-disc and disc-wall).
    pub fn contact_count(&self) -> usize {
        self.neighbours.touching().count() + self.wall_contacts.len() + self.poly.contacts.len()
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
                let wall = self.walls.wall_of(c.j as usize);
                spring(c, d.material[i], wall.material, d.radius[i])
            })
            .sum();
        let polygons: f64 = self
            .poly
            .contacts
            .iter()
            .map(|c| {
                let p = &self.polygons;
                let a = c.a as usize;
                let (mat, r_eff) = match c.pair {
                    PolygonPair::Polygon => {
                        let b = c.b as usize;
                        let (ra, rb) = (p.rounding(a), p.rounding(b));
                        (p.material[b], ra * rb / (ra + rb))
                    }
                    PolygonPair::Disc => {
                        let b = c.b as usize;
                        let (ra, rb) = (p.rounding(a), d.radius[b]);
                        (d.material[b], ra * rb / (ra + rb))
                    }
                    PolygonPair::Wall => (self.walls.wall_of(c.b as usize).material, p.rounding(a)),
                };
                let record = Contact {
                    i: c.a,
                    j: c.b,
                    ft: c.ft,
                    ft_total: c.ft_total,
                    mr: c.mr,
                    normal_force: c.normal_force,
                    normal: c.normal,
                    point: c.point,
                    overlap: c.overlap,
                    damp: 0.0,
                };
                spring(&record, p.material[a], mat, r_eff)
            })
            .sum();
        discs + walls + polygons
    }
}

/// Dashpot coefficient `2 zeta sqrt(kn m*)` of discs `i` and `j`.
fn pair_damp(d: &Discs, pairs: &PairTable, i: usize, j: usize) -> f64 {
    let p = pairs.get(d.material[i] as usize, d.material[j] as usize);
    p.dashpot(1.0 / (d.inv_mass[i] + d.inv_mass[j]))
}
