//! Convex polygons (SAND's PBlock), stored as structure of arrays beside the discs.
//!
//! A polygon is a prism of unit thickness, as a disc is a cylinder: `m = rho A`, `I = rho J`
//! (its [`Polygon`]'s area and polar second moment about the centroid). Its position is the
//! centroid's, its angle turns the body-frame vertices, which are never changed: the world
//! vertices (the placed core of its rounded form, [`Rounded`]) are rebuilt from the angle once
//! per step, so rotation accumulates no distortion. A fixed polygon has zero inverse mass and
//! inertia.

use crate::sim::polygon::core::{CoreView, Placed};
use crate::sim::polygon::{Polygon, PolygonError, Rounded};
use glam::DVec2;

/// All polygons of a world, one entry per polygon in every vector.
#[derive(Clone, Debug, Default)]
pub struct Polygons {
    /// Centroids (m).
    pub pos: Vec<DVec2>,
    /// Velocities of the centroids (m/s).
    pub vel: Vec<DVec2>,
    /// Rotation angles (rad), counter-clockwise, of the body frame.
    pub angle: Vec<f64>,
    /// Angular velocities (rad/s), counter-clockwise.
    pub omega: Vec<f64>,
    /// Total force of the last evaluation (N).
    pub force: Vec<DVec2>,
    /// Total torque about the centroid of the last evaluation (N m).
    pub torque: Vec<f64>,
    /// Densities as given (kg/m^3).
    pub density: Vec<f64>,
    /// Masses (kg).
    pub mass: Vec<f64>,
    /// Moments of inertia about the centroid (kg m^2).
    pub inertia: Vec<f64>,
    /// Inverse masses; zero for fixed polygons.
    pub inv_mass: Vec<f64>,
    /// Inverse moments of inertia; zero for fixed polygons.
    pub inv_inertia: Vec<f64>,
    /// Material index of each polygon.
    pub material: Vec<u16>,
    /// Layer tag, carried for colouring and probes; no physics.
    pub layer: Vec<u32>,
    /// The polygon as given, in its body frame (about the centroid).
    pub shape: Vec<Polygon>,
    /// Its rounded form (core and rounding radius), in the body frame.
    pub rounded: Vec<Rounded>,
    /// The cores placed in the world at the current positions and angles, in one flat store
    /// (derived: placed by the drift, rebuilt by [`Polygons::place`] after every edit).
    pub(crate) cores: Placed,
    /// Velocities predicted to the instant of the evaluation (derived, as the discs' bodies).
    pub(crate) pred_vel: Vec<DVec2>,
    /// Angular velocities predicted likewise.
    pub(crate) pred_omega: Vec<f64>,
}

/// One polygon, as handed to [`Polygons::push`].
#[derive(Clone, Debug, PartialEq)]
pub struct PolygonInit {
    /// The shape in its body frame, about its centroid ([`Polygon::from_world`] gives it with
    /// the centroid).
    pub shape: Polygon,
    /// Rounding radius of the corners (m), below the inradius ([`Rounded::new`]).
    pub rounding: f64,
    /// Centroid (m).
    pub pos: DVec2,
    /// Angle of the body frame (rad).
    pub angle: f64,
    /// Velocity (m/s).
    pub vel: DVec2,
    /// Angular velocity (rad/s).
    pub omega: f64,
    /// Density (kg/m^3).
    pub density: f64,
    /// Material index.
    pub material: u16,
    /// True for a polygon that never moves.
    pub fixed: bool,
    /// Layer tag.
    pub layer: u32,
}

impl Polygons {
    /// Number of polygons.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// True when there are none.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// True when every per-polygon vector holds one entry per polygon.
    pub fn is_consistent(&self) -> bool {
        let n = self.pos.len();
        [
            self.vel.len(),
            self.angle.len(),
            self.omega.len(),
            self.force.len(),
            self.torque.len(),
            self.density.len(),
            self.mass.len(),
            self.inertia.len(),
            self.inv_mass.len(),
            self.inv_inertia.len(),
            self.material.len(),
            self.layer.len(),
            self.shape.len(),
            self.rounded.len(),
        ]
        .iter()
        .all(|&l| l == n)
    }

    /// Appends a polygon and returns its index; refuses a rounding its shape cannot take.
    pub fn push(&mut self, p: PolygonInit) -> Result<usize, PolygonError> {
        let rounded = Rounded::new(&p.shape, p.rounding)?;
        let mass = p.shape.mass(p.density);
        let inertia = p.shape.inertia(p.density);
        self.pos.push(p.pos);
        self.vel.push(if p.fixed { DVec2::ZERO } else { p.vel });
        self.angle.push(p.angle);
        self.omega.push(if p.fixed { 0.0 } else { p.omega });
        self.force.push(DVec2::ZERO);
        self.torque.push(0.0);
        self.density.push(p.density);
        self.mass.push(mass);
        self.inertia.push(inertia);
        self.inv_mass.push(if p.fixed { 0.0 } else { 1.0 / mass });
        self.inv_inertia
            .push(if p.fixed { 0.0 } else { 1.0 / inertia });
        self.material.push(p.material);
        self.layer.push(p.layer);
        self.shape.push(p.shape);
        // Only the new polygon's core and prediction: placing them all at each push made
        // building N polygons cost N^2 placements (minutes at 1e5). A world places them all
        // again when it starts and after every edit (and here if an edit left them behind).
        if self.cores.len() != self.len() - 1 {
            self.place_cores(self.len() - 1);
        }
        let (rounding, outer) = (rounded.rounding(), self.shape[self.len() - 1].radius());
        self.cores
            .push(rounded.core(), rounding, outer, p.pos, p.angle);
        self.rounded.push(rounded);
        self.pred_vel.resize(self.len() - 1, DVec2::ZERO);
        self.pred_vel.push(*self.vel.last().unwrap_or(&DVec2::ZERO));
        self.pred_omega.resize(self.len() - 1, 0.0);
        self.pred_omega.push(*self.omega.last().unwrap_or(&0.0));
        Ok(self.len() - 1)
    }

    /// Rebuilds the placed cores from the positions and angles, and the predicted velocities
    /// from the velocities (at rest of any prediction).
    pub(crate) fn place(&mut self) {
        self.place_cores(self.len());
        self.pred_vel.clone_from(&self.vel);
        self.pred_omega.clone_from(&self.omega);
    }

    /// The flat store of cores built anew for the first `n` polygons, at their positions and
    /// angles.
    pub(crate) fn place_cores(&mut self, n: usize) {
        let n = n.min(self.rounded.len()).min(self.pos.len());
        self.cores.clear();
        for i in 0..n {
            let r = &self.rounded[i];
            let outer = self.shape[i].radius();
            self.cores
                .push(r.core(), r.rounding(), outer, self.pos[i], self.angle[i]);
        }
    }

    /// The placed core of polygon `i` (its world vertices, shrunk by the rounding radius).
    #[inline]
    pub fn core(&self, i: usize) -> CoreView<'_> {
        self.cores.get(i)
    }

    /// Rounding radius of polygon `i` (m).
    pub fn rounding(&self, i: usize) -> f64 {
        self.rounded[i].rounding()
    }

    /// Bounding radius of polygon `i` about its centroid (m).
    pub fn radius(&self, i: usize) -> f64 {
        self.shape[i].radius()
    }

    /// The outline of polygon `i` in the world (the vertices as given, placed), into `out`.
    pub fn world_vertices(&self, i: usize, out: &mut Vec<DVec2>) {
        self.shape[i].world_vertices(self.pos[i], self.angle[i], out);
    }

    /// True when polygon `i` is fixed.
    #[inline]
    pub fn is_fixed(&self, i: usize) -> bool {
        self.inv_mass[i] == 0.0
    }

    /// Kinetic energy, translational plus rotational (J).
    pub fn kinetic_energy(&self) -> f64 {
        (0..self.len())
            .filter(|&i| !self.is_fixed(i))
            .map(|i| {
                0.5 * self.mass[i] * self.vel[i].length_squared()
                    + 0.5 * self.inertia[i] * self.omega[i] * self.omega[i]
            })
            .fold(0.0, |a, b| a + b)
    }

    /// Largest bounding radius, or 0 without polygons.
    pub fn max_radius(&self) -> f64 {
        (0..self.len()).map(|i| self.radius(i)).fold(0.0, f64::max)
    }

    /// Velocity of the point `p` of polygon `i` (m/s), with the predicted velocities.
    #[inline]
    pub(crate) fn pred_velocity_at(&self, i: usize, p: DVec2) -> DVec2 {
        self.pred_vel[i] + self.pred_omega[i] * (p - self.pos[i]).perp()
    }
}
