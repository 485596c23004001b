//! Velocity Verlet for the polygons: the same kick, drift and prediction as the discs', with
//! the rotation always on (a polygon's contacts make torques whatever the friction), and the
//! critical time step over polygons.
//!
//! The angle advances by `omega dt`; the body-frame vertices are never changed, the world
//! cores are rebuilt from the angle after the drift, so rotation accumulates no distortion.
//! The loop is sequential: polygons are few beside discs, and each is updated on its own, so
//! the result does not depend on the thread count either way.

use super::Bounds;
use crate::sim::particles::discs::Discs;
use crate::sim::particles::material::PairTable;
use crate::sim::particles::polygons::Polygons;
use crate::sim::polygon::{critical_step as polygon_step, inverse_mass_at};
use glam::DVec2;

/// What a polygon drift found: the largest motion of any point of a polygon in the step (m),
/// the largest predicted speed of any of their points (m/s), and the first polygon at fault
/// after the kick before it.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct PolygonDrift {
    pub travel: f64,
    pub speed: f64,
    pub fault: Option<usize>,
}

/// The largest speed of a point of polygon `i` (m/s), for velocity `v` and spin `w`.
#[inline]
fn point_speed(p: &Polygons, i: usize, v: DVec2, w: f64) -> f64 {
    v.length() + p.radius(i) * w.abs()
}

/// True when a polygon of bounding radius `radius` and rounding `rounding` at `x`, angle
/// `angle`, moving at `v` and turning at `w` is sound after a kick: the test of [`sound`]
/// without its message, taken for every polygon at every step.
#[inline(always)]
fn is_sound(
    bounds: &Bounds,
    x: DVec2,
    angle: f64,
    v: DVec2,
    w: f64,
    radius: f64,
    rounding: f64,
) -> bool {
    (x.x + x.y + v.x + v.y + w + angle).is_finite()
        && v.length_squared() <= bounds.max_speed2
        && v.length() + radius * w.abs() <= bounds.per_radius * rounding
}

/// True when polygon `i` is sound after a kick: finite, below the speed bound, and no point
/// moving more than `max_step_motion` of its rounding radius in a step (the rounded skin is
/// what keeps a face from passing through a thin wall).
pub(crate) fn sound(p: &Polygons, i: usize, bounds: &Bounds) -> Result<(), String> {
    let (x, v, w) = (p.pos[i], p.vel[i], p.omega[i]);
    if !(x.x + x.y + v.x + v.y + w + p.angle[i]).is_finite() {
        return Err("position or velocity is not a number".into());
    }
    if v.length_squared() > bounds.max_speed2 {
        return Err(format!(
            "speed {:.4e} m/s above the bound {:.4e} m/s",
            v.length(),
            bounds.max_speed2.sqrt()
        ));
    }
    let s = point_speed(p, i, v, w);
    let reach = bounds.per_radius * p.rounding(i);
    if s > reach {
        return Err(format!(
            "a point moves {:.3} times the bound of one step's motion (max_step_motion of \
             the rounding radius): speed of its fastest point {s:.4e} m/s",
            s / reach
        ));
    }
    Ok(())
}

/// The second half kick of the step before (with `kick`, each polygon then checked against
/// its bounds), the half kick and the drift of this one; the forces set to gravity, the
/// velocities predicted to the new time and the cores placed.
pub(crate) fn drift(
    p: &mut Polygons,
    gravity: DVec2,
    dt: f64,
    kick: Option<&Bounds>,
) -> PolygonDrift {
    let h = 0.5 * dt;
    let mut out = PolygonDrift::default();
    let n = p.len();
    p.pred_vel.resize(n, DVec2::ZERO);
    p.pred_omega.resize(n, 0.0);
    if p.cores.len() != n {
        p.place_cores(n);
    }
    // The fields borrowed one by one, each cut to `n`, so that the loop reads them without a
    // bounds check; the arithmetic is that of `half_kick` and of the drift, in that order.
    let Polygons {
        pos,
        vel,
        angle,
        omega,
        force,
        torque,
        mass,
        inv_mass,
        inv_inertia,
        cores,
        pred_vel,
        pred_omega,
        ..
    } = p;
    let (pos, vel, angle, omega) = (
        &mut pos[..n],
        &mut vel[..n],
        &mut angle[..n],
        &mut omega[..n],
    );
    let (force, torque, mass) = (&mut force[..n], &mut torque[..n], &mass[..n]);
    let (inv_mass, inv_inertia) = (&inv_mass[..n], &inv_inertia[..n]);
    let (pred_vel, pred_omega) = (&mut pred_vel[..n], &mut pred_omega[..n]);
    for i in 0..n {
        let (im, ii) = (inv_mass[i], inv_inertia[i]);
        // The radii from the cores' store (one line beside the core it places next).
        let (radius, rounding) = (cores.outer_radius(i), cores.rounding(i));
        if let Some(bounds) = kick {
            if im > 0.0 {
                vel[i] += force[i] * (im * h);
                omega[i] += torque[i] * (ii * h);
            }
            if out.fault.is_none()
                && !is_sound(bounds, pos[i], angle[i], vel[i], omega[i], radius, rounding)
            {
                out.fault = Some(i);
            }
        }
        let (mut pv, mut pw) = (DVec2::ZERO, 0.0);
        if im > 0.0 {
            let a = force[i] * im;
            vel[i] += a * h;
            pos[i] += vel[i] * dt;
            pv = vel[i] + a * h;
            let alpha = torque[i] * ii;
            omega[i] += alpha * h;
            angle[i] += omega[i] * dt;
            pw = omega[i] + alpha * h;
            force[i] = gravity * mass[i];
        } else {
            force[i] = DVec2::ZERO;
        }
        torque[i] = 0.0;
        pred_vel[i] = pv;
        pred_omega[i] = pw;
        out.travel = out
            .travel
            .max((vel[i].length() + radius * omega[i].abs()) * dt);
        out.speed = out.speed.max(pv.length() + radius * pw.abs());
        cores.place_at(i, pos[i], angle[i]);
    }
    out
}

/// `v += f (im h)`, `omega += t (ii h)` for polygon `i` (a fixed one is left alone).
#[inline]
fn half_kick(p: &mut Polygons, i: usize, h: f64) {
    if p.inv_mass[i] > 0.0 {
        p.vel[i] += p.force[i] * (p.inv_mass[i] * h);
        p.omega[i] += p.torque[i] * (p.inv_inertia[i] * h);
    }
}

/// The second half kick of every polygon; the first at fault after it, if any.
pub(crate) fn kick(p: &mut Polygons, dt: f64, bounds: &Bounds) -> Option<usize> {
    let mut fault = None;
    for i in 0..p.len() {
        half_kick(p, i, 0.5 * dt);
        let (rs, r) = (p.rounding(i), p.radius(i));
        if fault.is_none() && !is_sound(bounds, p.pos[i], p.angle[i], p.vel[i], p.omega[i], r, rs) {
            fault = Some(i);
        }
    }
    fault
}

/// Sets each polygon's force to its weight and its torque to zero.
pub(crate) fn reset_forces(p: &mut Polygons, gravity: DVec2) {
    for i in 0..p.len() {
        p.force[i] = if p.inv_mass[i] > 0.0 {
            gravity * p.mass[i]
        } else {
            DVec2::ZERO
        };
        p.torque[i] = 0.0;
    }
}

/// Contact points a polygon may have with one other body at once, for the critical step:
/// flush faces of two polygons count each corner twice (docs/polygons.md).
const POINTS_POLYGON: usize = 4;
/// A face on a wall or a fixed body: its two ends.
const POINTS_RIGID: usize = 2;

/// The critical step over the polygons (s): every polygon against walls of `wall_materials`
/// and fixed bodies, against the other polygons and against the discs, with `N` springs at
/// a lever of the bounding radius ([`crate::sim::polygon::critical_step`]: `w^2 <= N kn
/// (1/m + R^2/I)` summed over the two bodies), the tangential springs likewise. Infinite
/// without a moving polygon.
pub fn critical_step(
    polygons: &Polygons,
    discs: &Discs,
    pairs: &PairTable,
    wall_materials: &[u16],
) -> f64 {
    let n_mat = pairs.len();
    // The largest inverse mass at the bounding radius of a moving polygon of each material,
    // and of a moving disc (1/m + r^2/I = 3/m).
    let mut poly = vec![0.0f64; n_mat];
    let mut disc = vec![0.0f64; n_mat];
    let mut rigid = vec![false; n_mat];
    for &w in wall_materials {
        rigid[w as usize] = true;
    }
    for i in 0..polygons.len() {
        let m = polygons.material[i] as usize;
        if polygons.is_fixed(i) {
            rigid[m] = true;
        } else {
            let inv = inverse_mass_at(polygons.mass[i], polygons.inertia[i], polygons.radius(i));
            poly[m] = poly[m].max(inv);
        }
    }
    for i in 0..discs.len() {
        let m = discs.material[i] as usize;
        if discs.is_fixed(i) {
            rigid[m] = true;
        } else {
            disc[m] = disc[m].max(3.0 / discs.mass[i]);
        }
    }
    let limit = |a: usize, b: usize, inv: f64, points: usize| {
        let p = pairs.get(a, b);
        let mut dt = polygon_step(p.kn, p.zeta, inv, points);
        if p.mu > 0.0 && p.kt > 0.0 {
            dt = dt.min(2.0 / (points as f64 * p.kt * inv).sqrt());
        }
        dt
    };
    let mut dt = f64::INFINITY;
    for a in 0..n_mat {
        if poly[a] == 0.0 {
            continue;
        }
        let mut any = false;
        for b in 0..n_mat {
            if rigid[b] {
                dt = dt.min(limit(a, b, poly[a], POINTS_RIGID));
                any = true;
            }
            if poly[b] > 0.0 {
                dt = dt.min(limit(a, b, poly[a] + poly[b], POINTS_POLYGON));
                any = true;
            }
            if disc[b] > 0.0 {
                dt = dt.min(limit(a, b, poly[a] + disc[b], 1));
                any = true;
            }
        }
        if !any {
            dt = dt.min(limit(a, a, poly[a], POINTS_RIGID));
        }
    }
    dt
}
