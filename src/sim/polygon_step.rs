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
