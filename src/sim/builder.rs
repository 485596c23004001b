//! How a [`World`] is made: from its discs, materials and settings, with walls, a saved
//! state to continue from, and the kernels' choice, each given by name.

use crate::sim::detect::Neighbours;
use crate::sim::detect::contact::Contact;
use crate::sim::detect::polygons::{PolygonContact, PolygonState};
use crate::sim::error::SimError;
use crate::sim::forces::split::Split;
use crate::sim::integrate;
use crate::sim::particles::discs::Discs;
use crate::sim::particles::material::{Material, PairTable};
use crate::sim::particles::polygons::Polygons;
use crate::sim::simd::Kernel;
use crate::sim::walls::{Wall, WallSet};
use crate::sim::world::{Scratch, Settings, World};
use glam::DVec2;
use std::sync::OnceLock;

/// What a saved run carries to continue exactly: its time and step count, the contacts'
/// history, and whether the discs' forces are those of its last evaluation.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SavedState {
    /// Simulated time (s).
    pub time: f64,
    /// Steps done.
    pub steps: u64,
    /// Disc-disc contacts with their tangential history, sorted by pair.
    pub disc_contacts: Vec<Contact>,
    /// Disc-wall contacts with their history, sorted by `(disc, primitive)`.
    pub wall_contacts: Vec<Contact>,
    /// Polygon contacts with their history, sorted by [`PolygonContact::key`].
    pub polygon_contacts: Vec<PolygonContact>,
    /// True when the discs' forces and torques are those of the last evaluation of the saved
    /// run: they are kept, and the run continues to the bit. Otherwise they are evaluated.
    pub forces_evaluated: bool,
}

/// Makes a [`World`]: `WorldBuilder::new(discs, materials, pairs, settings)`, then the
/// optional parts, then [`WorldBuilder::build`].
#[derive(Clone, Debug)]
pub struct WorldBuilder {
    discs: Discs,
    polygons: Polygons,
    walls: Vec<Wall>,
    materials: Vec<Material>,
    pairs: PairTable,
    settings: Settings,
    state: SavedState,
    kernel: Kernel,
}

impl WorldBuilder {
    /// A world of `discs` with their `materials` and the contact parameters of each pair of
    /// them, run with `settings`: no walls, a fresh start at time zero.
    pub fn new(
        discs: Discs,
        materials: Vec<Material>,
        pairs: PairTable,
        settings: Settings,
    ) -> Self {
        Self {
            discs,
            polygons: Polygons::default(),
            walls: Vec::new(),
            materials,
            pairs,
            settings,
            state: SavedState::default(),
            kernel: Kernel::default(),
        }
    }

    /// With these polygons (none by default).
    pub fn polygons(mut self, polygons: Polygons) -> Self {
        self.polygons = polygons;
        self
    }

    /// With these walls.
    pub fn walls(mut self, walls: Vec<Wall>) -> Self {
        self.walls = walls;
        self
    }

    /// Continuing the saved run `state`.
    pub fn resume(mut self, state: SavedState) -> Self {
        self.state = state;
        self
    }

    /// Taking these kernels in the hot loops (by default AVX2 where the processor has it).
    pub fn kernel(mut self, kernel: Kernel) -> Self {
        self.kernel = kernel;
        self
    }

    /// The world, ready for [`World::step`]: walls placed, the Verlet list built, the saved
    /// history taken over, and the forces evaluated (or, from a saved evaluation, kept).
    pub fn build(self) -> Result<World, SimError> {
        let walls = WallSet::new(self.walls);
        let n_walls = walls.walls().len();
        let state = self.state;
        let mut w = World {
            discs: self.discs,
            polygons: self.polygons,
            poly: PolygonState::default(),
            walls,
            materials: self.materials,
            pairs: self.pairs,
            settings: self.settings,
            time: state.time,
            steps: state.steps,
            neighbours: Neighbours::default(),
            wall_contacts: state.wall_contacts,
            wall_force: vec![DVec2::ZERO; n_walls],
            timing: None,
            scratch: Scratch::default(),
            spin: false,
            split: Split::default(),
            avx2: self.kernel.avx2(),
            lanes_ran: false,
            contact_cache: OnceLock::new(),
        };
        w.take_dashpots();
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
        w.neighbours.restore(&state.disc_contacts);
        w.start_polygons(state.polygon_contacts);
        if state.forces_evaluated {
            w.restore_contact_geometry();
        } else {
            integrate::reset_forces(&mut w.discs, w.settings.gravity);
            integrate::polygons::reset_forces(&mut w.polygons, w.settings.gravity);
            w.evaluate()?;
        }
        Ok(w)
    }
}

impl World {
    /// The evaluation takes a lasting wall contact's dashpot from its history: that of its
    /// disc and wall now, whatever a saved state holds.
    fn take_dashpots(&mut self) {
        let mut contacts = std::mem::take(&mut self.wall_contacts);
        for c in &mut contacts {
            let (i, p) = (c.i as usize, c.j as usize);
            if p < self.walls.prims().len() && i < self.discs.len() {
                c.damp = self.wall_params(i, p).dashpot(self.discs.mass[i]);
            }
        }
        self.wall_contacts = contacts;
    }
}
