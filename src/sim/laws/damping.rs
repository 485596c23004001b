//! Damping schemes, off by default; each costs nothing when off.
//!
//! - **Local non-viscous** (Cundall): per component `k` of force and torque,
//!   `F_d,k = -alpha |F_k| sign(v_k)`, `0 <= alpha < 1`. It vanishes in steady motion and is not
//!   physical: for quasi-static states (PFC's default 0.7, Yade's 0.2).
//! - **Global viscous** (mass proportional): `F_d = -c m v`, `M_d = -c I w`: a free disc's
//!   speed decays as `exp(-c t)`.
//! - **Rayleigh**, `C = a M + b K`, at the contact level: the mass part as global viscous with
//!   `c = a`, the stiffness part a dashpot `b kn` (normal) and `b kt` (tangential) in every
//!   contact; modal damping ratios `zeta_j = a / (2 w_j) + b w_j / 2`.
//! - **Adaptive** (Cundall 1982, 1987): a servo on a viscous coefficient `c` that keeps the
//!   power the damping absorbs, `c m v^2`, at a set fraction `ratio` of the magnitude of the
//!   rate of change of kinetic energy, `|F . v|`: one coefficient for all discs (global) or one
//!   per disc (local). Oscillating discs get damped near critically; discs in steady motion,
//!   whose kinetic energy does not change, are left alone. No coefficient to tune.

use crate::sim::particles::Body;
use crate::sim::particles::discs::Discs;
use crate::sim::particles::polygons::Polygons;
use glam::DVec2;

/// The damping of a scene.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Damping {
    /// No damping beyond the contacts' dashpots.
    #[default]
    None,
    /// Cundall's local non-viscous damping.
    Local {
        /// Damping factor, in [0, 1).
        alpha: f64,
    },
    /// Mass-proportional viscous damping.
    Viscous {
        /// Coefficient (1/s).
        c: f64,
    },
    /// Rayleigh damping at the contact level.
    Rayleigh {
        /// Mass-proportional coefficient `a` (1/s).
        mass: f64,
        /// Stiffness-proportional coefficient `b` (s).
        stiffness: f64,
    },
    /// Adaptive viscous damping, one coefficient for all discs.
    AutoGlobal {
        /// Power absorbed over the rate of change of kinetic energy (Cundall: 0.5).
        ratio: f64,
    },
    /// Adaptive viscous damping, one coefficient per disc.
    AutoLocal {
        /// Power absorbed over the rate of change of kinetic energy.
        ratio: f64,
    },
}

impl Damping {
    /// The stiffness-proportional coefficient applied in the contacts (Rayleigh's `b`).
    pub fn contact_stiffness(&self) -> f64 {
        match *self {
            Damping::Rayleigh { stiffness, .. } => stiffness,
            _ => 0.0,
        }
    }
}

/// The servo's state of the adaptive schemes.
#[derive(Clone, Debug, Default)]
pub struct AutoState {
    /// Present coefficients (1/s): one (global) or one per disc (local).
    pub c: Vec<f64>,
}

/// Relative change of the servo's coefficient per step.
const SERVO_GAIN: f64 = 0.02;

/// Applies `damping` to the forces and torques of `d`, with the velocities of the instant
/// (`bodies`, as predicted by the step), and of the polygons `p` (their predicted velocities)
/// after the discs; `dt` bounds the viscous coefficients (`c dt <= 0.5`, stable and never
/// reversing a velocity). The adaptive global scheme's one coefficient sees the discs and the
/// polygons; the local one keeps one per disc, then one per polygon.
pub fn apply(
    damping: &Damping,
    auto: &mut AutoState,
    d: &mut Discs,
    bodies: &[Body],
    p: &mut Polygons,
    dt: f64,
) {
    let vel = |i: usize| bodies[i].vel;
    let omega = |i: usize| bodies[i].omega;
    let c_max = 0.5 / dt;
    let viscous = |d: &mut Discs, i: usize, c: f64| {
        d.force[i] -= vel(i) * (c * d.mass[i]);
        d.torque[i] -= omega(i) * (c * d.inertia(i));
    };
    match *damping {
        Damping::None => {}
        Damping::Local { alpha } => {
            for i in 0..d.len() {
                if d.inv_mass[i] == 0.0 {
                    continue;
                }
                let (f, v) = (d.force[i], vel(i));
                d.force[i] -= DVec2::new(f.x.abs() * sign(v.x), f.y.abs() * sign(v.y)) * alpha;
                d.torque[i] -= alpha * d.torque[i].abs() * sign(omega(i));
            }
            for i in 0..p.len() {
                if p.inv_mass[i] == 0.0 {
                    continue;
                }
                let (f, v) = (p.force[i], p.pred_vel[i]);
                p.force[i] -= DVec2::new(f.x.abs() * sign(v.x), f.y.abs() * sign(v.y)) * alpha;
                p.torque[i] -= alpha * p.torque[i].abs() * sign(p.pred_omega[i]);
            }
        }
        Damping::Viscous { c } | Damping::Rayleigh { mass: c, .. } => {
            for i in 0..d.len() {
                if d.inv_mass[i] > 0.0 {
                    viscous(d, i, c.min(c_max));
                }
            }
            for i in 0..p.len() {
                viscous_polygon(p, i, c.min(c_max));
            }
        }
        Damping::AutoGlobal { ratio } => {
            let (mut absorbed, mut change) = (0.0, 0.0);
            for i in 0..d.len() {
                if d.inv_mass[i] > 0.0 {
                    absorbed +=
                        d.mass[i] * vel(i).length_squared() + d.inertia(i) * omega(i) * omega(i);
                    change += d.force[i].dot(vel(i)).abs() + (d.torque[i] * omega(i)).abs();
                }
            }
            for i in 0..p.len() {
                if p.inv_mass[i] > 0.0 {
                    let (v, w) = (p.pred_vel[i], p.pred_omega[i]);
                    absorbed += p.mass[i] * v.length_squared() + p.inertia[i] * w * w;
                    change += p.force[i].dot(v).abs() + (p.torque[i] * w).abs();
                }
            }
            if auto.c.len() != 1 {
                auto.c = vec![1e-3 * c_max];
            }
            let c = servo(&mut auto.c[0], absorbed, change, ratio, c_max);
            for i in 0..d.len() {
                if d.inv_mass[i] > 0.0 {
                    viscous(d, i, c);
                }
            }
            for i in 0..p.len() {
                viscous_polygon(p, i, c);
            }
        }
        Damping::AutoLocal { ratio } => {
            if auto.c.len() != d.len() + p.len() {
                auto.c = vec![1e-3 * c_max; d.len() + p.len()];
            }
            for i in 0..d.len() {
                if d.inv_mass[i] == 0.0 {
                    continue;
                }
                let absorbed =
                    d.mass[i] * vel(i).length_squared() + d.inertia(i) * omega(i) * omega(i);
                let change = d.force[i].dot(vel(i)).abs() + (d.torque[i] * omega(i)).abs();
                let c = servo(&mut auto.c[i], absorbed, change, ratio, c_max);
                viscous(d, i, c);
            }
            for i in 0..p.len() {
                if p.inv_mass[i] == 0.0 {
                    continue;
                }
                let (v, w) = (p.pred_vel[i], p.pred_omega[i]);
                let absorbed = p.mass[i] * v.length_squared() + p.inertia[i] * w * w;
                let change = p.force[i].dot(v).abs() + (p.torque[i] * w).abs();
                let c = servo(&mut auto.c[d.len() + i], absorbed, change, ratio, c_max);
                viscous_polygon(p, i, c);
            }
        }
    }
}

/// Mass-proportional viscous damping `-c m v`, `-c I w` of polygon `i` (none when fixed), with
/// its predicted velocities.
fn viscous_polygon(p: &mut Polygons, i: usize, c: f64) {
    if p.inv_mass[i] > 0.0 {
        p.force[i] -= p.pred_vel[i] * (c * p.mass[i]);
        p.torque[i] -= p.pred_omega[i] * (c * p.inertia[i]);
    }
}

/// The sign of `x`, 0 for 0 (a component at rest is not damped).
#[inline]
fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// One step of the servo: raises `c` when the power it absorbs, `c * absorbed`, falls short
/// of `ratio * change`, lowers it otherwise; returns the new coefficient.
fn servo(c: &mut f64, absorbed: f64, change: f64, ratio: f64, c_max: f64) -> f64 {
    let power = *c * absorbed;
    let goal = ratio * change;
    if power < goal {
        *c *= 1.0 + SERVO_GAIN;
    } else if power > goal {
        *c *= 1.0 - SERVO_GAIN;
    }
    *c = c.clamp(1e-6 * c_max, c_max);
    *c
}
