//! The loops of velocity Verlet over the discs, in chunks on rayon's threads. Each disc is
//! updated on its own and the reductions are maxima, so the result does not depend on how the
//! discs are shared among threads.

use super::discs::Discs;
use super::world::Body;
use glam::DVec2;
use rayon::prelude::*;

/// Discs per parallel task.
const CHUNK: usize = 1024;

/// The first half kick and the drift: `v += a dt/2`, `x += v dt` (spin likewise); fills the
/// contact loop's bodies with the positions and the velocities predicted to the end of the
/// step (`v + a dt/2`), and sets each force to the body force (gravity), ready for the
/// contacts. Returns the largest squared speed of the drift and of the prediction. Without
/// `spin` (no disc turns and nothing can make a torque) the rotation is left alone.
pub(crate) fn drift(
    d: &mut Discs,
    bodies: &mut Vec<Body>,
    gravity: DVec2,
    dt: f64,
    spin: bool,
) -> (f64, f64) {
    bodies.resize(d.len(), Body::default());
    (
        d.pos.par_chunks_mut(CHUNK),
        d.vel.par_chunks_mut(CHUNK),
        d.angle.par_chunks_mut(CHUNK),
        d.omega.par_chunks_mut(CHUNK),
        d.force.par_chunks_mut(CHUNK),
        d.torque.par_chunks_mut(CHUNK),
        d.mass.par_chunks(CHUNK),
        d.inv_mass.par_chunks(CHUNK),
        d.inv_inertia.par_chunks(CHUNK),
        d.radius.par_chunks(CHUNK),
        bodies.par_chunks_mut(CHUNK),
    )
        .into_par_iter()
        .map(|(x, v, angle, w, f, t, m, im, ii, r, b)| {
            let n = x.len();
            let (v, angle, w, f, t) = (
                &mut v[..n],
                &mut angle[..n],
                &mut w[..n],
                &mut f[..n],
                &mut t[..n],
            );
            let (m, im, ii, r, b) = (&m[..n], &im[..n], &ii[..n], &r[..n], &mut b[..n]);
            let h = 0.5 * dt;
            let (mut drift2, mut pred2) = (0.0f64, 0.0f64);
            for k in 0..n {
                let (mut pv, mut pw) = (DVec2::ZERO, 0.0);
                if im[k] > 0.0 {
                    let a = f[k] * im[k];
                    v[k] += a * h;
                    x[k] += v[k] * dt;
                    pv = v[k] + a * h;
                    if spin {
                        let alpha = t[k] * ii[k];
                        w[k] += alpha * h;
                        angle[k] += w[k] * dt;
                        pw = w[k] + alpha * h;
                    }
                }
                f[k] = body_force(gravity, m[k], im[k]);
                t[k] = 0.0;
                b[k] = Body {
                    pos: x[k],
                    vel: pv,
                    omega: pw,
                    radius: r[k],
                    inv_mass: im[k],
                };
                // Maxima by selects (a NaN is left out, as `f64::max` leaves it; the kick's
                // checks catch it).
                let (v2, p2) = (v[k].length_squared(), pv.length_squared());
                drift2 = if v2 > drift2 { v2 } else { drift2 };
                pred2 = if p2 > pred2 { p2 } else { pred2 };
            }
            (drift2, pred2)
        })
        .reduce(|| (0.0, 0.0), |a, b| (a.0.max(b.0), a.1.max(b.1)))
}

/// The weight of a disc of mass `m`, none for a fixed disc (`inv_mass` zero).
#[inline]
fn body_force(gravity: DVec2, m: f64, inv_mass: f64) -> DVec2 {
    if inv_mass > 0.0 {
        gravity * m
    } else {
        DVec2::ZERO
    }
}

/// Sets each force to the body force and each torque to zero.
pub(crate) fn reset_forces(d: &mut Discs, gravity: DVec2) {
    for i in 0..d.len() {
        d.force[i] = body_force(gravity, d.mass[i], d.inv_mass[i]);
        d.torque[i] = 0.0;
    }
}

/// The second half kick, `v += a dt/2`; returns true when some disc is not finite, is faster
/// than `max_speed`, or would move more than `max_step_motion` of its radius in a step (the
/// caller then finds which).
pub(crate) fn kick(
    d: &mut Discs,
    dt: f64,
    max_speed: f64,
    max_step_motion: f64,
    spin: bool,
) -> bool {
    // Squared bounds: `!(x <= bound)` is also true for a NaN.
    let max_speed2 = max_speed * max_speed;
    let per_radius = max_step_motion / dt;
    (
        d.vel.par_chunks_mut(CHUNK),
        d.omega.par_chunks_mut(CHUNK),
        d.force.par_chunks(CHUNK),
        d.torque.par_chunks(CHUNK),
        d.inv_mass.par_chunks(CHUNK),
        d.inv_inertia.par_chunks(CHUNK),
        d.pos.par_chunks(CHUNK),
        d.radius.par_chunks(CHUNK),
    )
        .into_par_iter()
        .map(|(v, w, f, t, im, ii, x, r)| {
            let n = v.len();
            let (w, f, t, im, ii, x, r) = (
                &mut w[..n],
                &f[..n],
                &t[..n],
                &im[..n],
                &ii[..n],
                &x[..n],
                &r[..n],
            );
            let h = 0.5 * dt;
            let mut bad = false;
            for k in 0..n {
                if im[k] > 0.0 {
                    v[k] += f[k] * (im[k] * h);
                    if spin {
                        w[k] += t[k] * (ii[k] * h);
                    }
                }
                let v2 = v[k].length_squared();
                let reach = per_radius * r[k];
                // A NaN or an infinity carries into the sum (as would an overflow, far past any
                // sound run); `&`, not `&&`: no branch.
                let finite = (w[k] + x[k].x + x[k].y).is_finite();
                bad |= !((v2 <= max_speed2) & (v2 <= reach * reach) & finite);
            }
            bad
        })
        .reduce(|| false, |a, b| a || b)
}
