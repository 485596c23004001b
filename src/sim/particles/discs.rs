//! Discs (SAND's DBlock), stored as structure of arrays.

use glam::DVec2;
use std::f64::consts::PI;

/// All discs of a world, one entry per disc in every vector.
///
/// A disc is a cylinder of unit thickness: `m = rho pi r^2`, `I = m r^2 / 2`. A fixed disc has
/// zero inverse mass and inertia: it takes part in contacts but never moves.
#[derive(Clone, Debug, Default)]
pub struct Discs {
    /// Centre positions (m).
    pub pos: Vec<DVec2>,
    /// Velocities (m/s), at the same time as `pos`.
    pub vel: Vec<DVec2>,
    /// Rotation angles (rad), counter-clockwise.
    pub angle: Vec<f64>,
    /// Angular velocities (rad/s), counter-clockwise.
    pub omega: Vec<f64>,
    /// Total force of the last evaluation (N).
    pub force: Vec<DVec2>,
    /// Total torque of the last evaluation (N m).
    pub torque: Vec<f64>,
    /// Radii (m).
    pub radius: Vec<f64>,
    /// Densities as given (kg/m^3); masses derive from them.
    pub density: Vec<f64>,
    /// Masses (kg).
    pub mass: Vec<f64>,
    /// Inverse masses; zero for fixed discs.
    pub inv_mass: Vec<f64>,
    /// Inverse moments of inertia; zero for fixed discs.
    pub inv_inertia: Vec<f64>,
    /// Material index of each disc.
    pub material: Vec<u16>,
    /// Layer (stratigraphy) tag, carried for colouring and probes; no physics.
    pub layer: Vec<u32>,
}

/// One disc, as handed to [`Discs::push`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiscInit {
    /// Centre (m).
    pub pos: DVec2,
    /// Velocity (m/s).
    pub vel: DVec2,
    /// Angular velocity (rad/s).
    pub omega: f64,
    /// Rotation angle (rad).
    pub angle: f64,
    /// Radius (m).
    pub radius: f64,
    /// Density (kg/m^3).
    pub density: f64,
    /// Material index.
    pub material: u16,
    /// True for a disc that never moves.
    pub fixed: bool,
    /// Layer tag.
    pub layer: u32,
}

impl Discs {
    /// Number of discs.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// True when every per-disc vector holds one entry per disc (what [`Discs::push`] keeps;
    /// a hand edit must keep it too).
    pub fn is_consistent(&self) -> bool {
        let n = self.pos.len();
        [
            self.vel.len(),
            self.angle.len(),
            self.omega.len(),
            self.force.len(),
            self.torque.len(),
            self.radius.len(),
            self.density.len(),
            self.mass.len(),
            self.inv_mass.len(),
            self.inv_inertia.len(),
            self.material.len(),
            self.layer.len(),
        ]
        .iter()
        .all(|&l| l == n)
    }

    /// True when there are no discs.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Appends a disc and returns its index.
    pub fn push(&mut self, d: DiscInit) -> usize {
        let mass = d.density * PI * d.radius * d.radius;
        let inertia = 0.5 * mass * d.radius * d.radius;
        self.pos.push(d.pos);
        self.vel.push(if d.fixed { DVec2::ZERO } else { d.vel });
        self.angle.push(d.angle);
        self.omega.push(if d.fixed { 0.0 } else { d.omega });
        self.force.push(DVec2::ZERO);
        self.torque.push(0.0);
        self.radius.push(d.radius);
        self.density.push(d.density);
        self.mass.push(mass);
        self.inv_mass.push(if d.fixed { 0.0 } else { 1.0 / mass });
        self.inv_inertia
            .push(if d.fixed { 0.0 } else { 1.0 / inertia });
        self.material.push(d.material);
        self.layer.push(d.layer);
        self.len() - 1
    }

    /// True when disc `i` is fixed.
    #[inline]
    pub fn is_fixed(&self, i: usize) -> bool {
        self.inv_mass[i] == 0.0
    }

    /// Moment of inertia of disc `i`.
    pub fn inertia(&self, i: usize) -> f64 {
        0.5 * self.mass[i] * self.radius[i] * self.radius[i]
    }

    /// Kinetic energy, translational plus rotational (J).
    pub fn kinetic_energy(&self) -> f64 {
        (0..self.len())
            .filter(|&i| !self.is_fixed(i))
            .map(|i| {
                0.5 * self.mass[i] * self.vel[i].length_squared()
                    + 0.5 * self.inertia(i) * self.omega[i] * self.omega[i]
            })
            .fold(0.0, |a, b| a + b)
    }

    /// Largest radius, or 0 without discs.
    pub fn max_radius(&self) -> f64 {
        self.radius.iter().copied().fold(0.0, f64::max)
    }
}
