//! The loops of velocity Verlet over the discs, in chunks on rayon's threads. Each disc is
//! updated on its own and the reductions are maxima, so the result does not depend on how the
//! discs are shared among threads.

use super::cpu::use_avx2;
use super::discs::Discs;
use super::world::Body;
use glam::DVec2;
use rayon::prelude::*;

/// Discs per parallel task.
const CHUNK: usize = 1024;

/// The bounds a disc must keep after a kick: on the square of its speed, absolutely and per
/// radius.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Bounds {
    /// The largest speed, squared (m^2/s^2).
    pub max_speed2: f64,
    /// The largest speed per metre of radius (1/s): the largest motion in a step, in radii,
    /// over the step.
    pub per_radius: f64,
}

impl Bounds {
    pub(crate) fn new(max_speed: f64, max_step_motion: f64, dt: f64) -> Self {
        Self {
            max_speed2: max_speed * max_speed,
            per_radius: max_step_motion / dt,
        }
    }

    /// What is wrong with a disc at `x`, of radius `r`, moving at `v` and turning at `w`
    /// after a kick: `[not finite, too fast, too far in a step]`, with no branch.
    #[inline(always)]
    fn faults(&self, x: DVec2, v: DVec2, w: f64, r: f64) -> [bool; 3] {
        let v2 = v.length_squared();
        let reach = self.per_radius * r;
        // A NaN or an infinity carries into the sum (as would an overflow, far past any sound
        // run); where the sum is finite, so is `v2`.
        let finite = (w + x.x + x.y + v2).is_finite();
        [!finite, v2 > self.max_speed2, v2 > reach * reach]
    }

    /// True when the disc is sound (see [`Self::faults`]); `&`, not `&&`: no branch.
    #[inline(always)]
    fn sound(&self, x: DVec2, v: DVec2, w: f64, r: f64) -> bool {
        let [nan, fast, far] = self.faults(x, v, w, r);
        !(nan | fast | far)
    }
}

/// What is wrong with a disc after a kick (see [`Bounds::faults`]), the first of the three.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Fault {
    NotANumber,
    TooFast,
    TooFar,
}

/// The fault of disc `i` after its kick, if any.
pub(crate) fn fault(d: &Discs, i: usize, bounds: &Bounds) -> Option<Fault> {
    match bounds.faults(d.pos[i], d.vel[i], d.omega[i], d.radius[i]) {
        [true, _, _] => Some(Fault::NotANumber),
        [_, true, _] => Some(Fault::TooFast),
        [_, _, true] => Some(Fault::TooFar),
        _ => None,
    }
}

/// What a drift found: the largest squared speed of the drift and of the prediction, and the
/// first disc (if any) at fault after the kick that came before it.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Drifted {
    pub drift2: f64,
    pub pred2: f64,
    pub fault: Option<usize>,
}

impl Drifted {
    const NONE: Self = Self {
        drift2: 0.0,
        pred2: 0.0,
        fault: None,
    };

    fn join(self, o: Self) -> Self {
        Self {
            drift2: self.drift2.max(o.drift2),
            pred2: self.pred2.max(o.pred2),
            fault: match (self.fault, o.fault) {
                (Some(a), Some(b)) => Some(a.min(b)),
                (a, b) => a.or(b),
            },
        }
    }
}

/// The first half kick and the drift: `v += a dt/2`, `x += v dt` (spin likewise); fills the
/// contact loop's bodies with the positions and the velocities predicted to the end of the
/// step (`v + a dt/2`), and sets each force to the body force (gravity), ready for the
/// contacts. Without `spin` (no disc turns and nothing can make a torque) the rotation is left
/// alone.
///
/// With `kick`, the second half kick of the step before comes first, in the same pass (the
/// same operations on each disc as [`kick`] then the drift): a disc at fault after it is not
/// drifted, and the result names the first such disc (the run stops there).
///
/// Where the processor has AVX2 ([`use_avx2`]), four discs are done at a time, with the same
/// operations and so the same bits.
pub(crate) fn drift(
    d: &mut Discs,
    bodies: &mut Vec<Body>,
    gravity: DVec2,
    dt: f64,
    spin: bool,
    kick: Option<&Bounds>,
) -> Drifted {
    let pass = Pass {
        gravity,
        dt,
        h: 0.5 * dt,
        spin,
        // The bounds are not read without the kick.
        bounds: kick.copied().unwrap_or(Bounds::new(0.0, 0.0, 1.0)),
    };
    match kick {
        None => drift_pass::<false>(d, bodies, &pass, use_avx2()),
        Some(_) => drift_pass::<true>(d, bodies, &pass, use_avx2()),
    }
}

/// What each disc's drift reads besides the disc.
#[derive(Clone, Copy, Debug)]
struct Pass {
    gravity: DVec2,
    dt: f64,
    /// Half the step.
    h: f64,
    spin: bool,
    bounds: Bounds,
}

/// One chunk of the discs, as the AVX drift takes it: every slice of one length.
#[cfg(target_arch = "x86_64")]
struct Chunk<'a> {
    x: &'a mut [DVec2],
    v: &'a mut [DVec2],
    angle: &'a mut [f64],
    w: &'a mut [f64],
    f: &'a mut [DVec2],
    t: &'a mut [f64],
    m: &'a [f64],
    im: &'a [f64],
    ii: &'a [f64],
    r: &'a [f64],
    b: &'a mut [Body],
}

/// One disc's kick (with `KICK`) and drift, its squared speeds taken into `out`'s maxima;
/// false, and the disc left as the kick left it, where it is at fault after the kick. The disc
/// is `[pos, vel, force]`, `[angle, omega, torque]`, `[mass, inv_mass, inv_inertia, radius]`
/// and its body.
#[inline(always)]
fn one<const KICK: bool>(
    p: &Pass,
    [x, v, f]: [&mut DVec2; 3],
    [angle, w, t]: [&mut f64; 3],
    [m, im, ii, r]: [f64; 4],
    b: &mut Body,
    out: &mut Drifted,
) -> bool {
    if KICK {
        half_kick(v, w, *f, *t, im, ii, p.h, p.spin);
        if !p.bounds.sound(*x, *v, *w, r) {
            return false;
        }
    }
    let (mut pv, mut pw) = (DVec2::ZERO, 0.0);
    if im > 0.0 {
        let a = *f * im;
        *v += a * p.h;
        *x += *v * p.dt;
        pv = *v + a * p.h;
        if p.spin {
            let alpha = *t * ii;
            *w += alpha * p.h;
            *angle += *w * p.dt;
            pw = *w + alpha * p.h;
        }
    }
    *f = body_force(p.gravity, m, im);
    *t = 0.0;
    *b = Body {
        pos: *x,
        vel: pv,
        omega: pw,
        radius: r,
        inv_mass: im,
        _pad: 0.0,
    };
    // Maxima by selects (a NaN is left out, as `f64::max` leaves it; the kick's checks catch
    // it).
    let (v2, p2) = (v.length_squared(), pv.length_squared());
    out.drift2 = if v2 > out.drift2 { v2 } else { out.drift2 };
    out.pred2 = if p2 > out.pred2 { p2 } else { out.pred2 };
    true
}

/// [`drift`], compiled with the kick (`KICK`, checked against the pass's bounds) or without,
/// four discs at a time with `avx2` (which must be true only where the processor has AVX2).
fn drift_pass<const KICK: bool>(
    d: &mut Discs,
    bodies: &mut Vec<Body>,
    p: &Pass,
    avx2: bool,
) -> Drifted {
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
        .enumerate()
        .map(|(c, (x, v, angle, w, f, t, m, im, ii, r, b))| {
            let n = x.len();
            let (v, angle, w, f, t) = (
                &mut v[..n],
                &mut angle[..n],
                &mut w[..n],
                &mut f[..n],
                &mut t[..n],
            );
            let (m, im, ii, r, b) = (&m[..n], &im[..n], &ii[..n], &r[..n], &mut b[..n]);
            let mut out = Drifted::NONE;
            // The first disc at fault, if any.
            let mut first = usize::MAX;
            #[cfg(target_arch = "x86_64")]
            if avx2 {
                let chunk = Chunk {
                    x,
                    v,
                    angle,
                    w,
                    f,
                    t,
                    m,
                    im,
                    ii,
                    r,
                    b,
                };
                // SAFETY: `avx2` is true only where the processor has AVX2.
                unsafe {
                    if p.spin {
                        avx::drift4::<KICK, true>(chunk, p, &mut out, &mut first);
                    } else {
                        avx::drift4::<KICK, false>(chunk, p, &mut out, &mut first);
                    }
                };
                out.fault = (first < n).then(|| c * CHUNK + first);
                return out;
            }
            #[cfg(not(target_arch = "x86_64"))]
            let _ = avx2;
            let p = *p;
            for k in 0..n {
                let disc = [&mut x[k], &mut v[k], &mut f[k]];
                let spin = [&mut angle[k], &mut w[k], &mut t[k]];
                let sound = one::<KICK>(
                    &p,
                    disc,
                    spin,
                    [m[k], im[k], ii[k], r[k]],
                    &mut b[k],
                    &mut out,
                );
                first = first.min(if sound { usize::MAX } else { k });
            }
            out.fault = (first < n).then(|| c * CHUNK + first);
            out
        })
        .reduce(|| Drifted::NONE, Drifted::join)
}

/// The second half kick of one disc, `v += f (im h)` (spin likewise, with `spin`); a fixed disc
/// (`im` zero) is left alone.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn half_kick(v: &mut DVec2, w: &mut f64, f: DVec2, t: f64, im: f64, ii: f64, h: f64, spin: bool) {
    if im > 0.0 {
        *v += f * (im * h);
        if spin {
            *w += t * (ii * h);
        }
    }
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

/// The second half kick, `v += a dt/2`; returns true when some disc is at fault after it
/// ([`Bounds::faults`]; the caller then finds which).
pub(crate) fn kick(d: &mut Discs, dt: f64, bounds: &Bounds, spin: bool) -> bool {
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
            let mut sound = true;
            for k in 0..n {
                half_kick(&mut v[k], &mut w[k], f[k], t[k], im[k], ii[k], h, spin);
                sound &= bounds.sound(x[k], v[k], w[k], r[k]);
            }
            !sound
        })
        .reduce(|| false, |a, b| a || b)
}

/// The drift four discs at a time, in AVX registers.
#[cfg(target_arch = "x86_64")]
mod avx {
    use super::{Chunk, Drifted, Pass, one};
    use crate::sim::world::Body;
    use glam::DVec2;
    use std::arch::x86_64::*;

    /// A chunk's slices as pointers to their first f64, all read and written through these
    /// (so that no reborrow of a slice invalidates them), and their one length.
    struct Raw {
        x: *mut f64,
        v: *mut f64,
        f: *mut f64,
        angle: *mut f64,
        w: *mut f64,
        t: *mut f64,
        m: *const f64,
        im: *const f64,
        ii: *const f64,
        r: *const f64,
        b: *mut f64,
        n: usize,
    }

    impl Raw {
        fn new(c: Chunk) -> Self {
            let n = c.x.len();
            assert!(
                [
                    c.v.len(),
                    c.f.len(),
                    c.b.len(),
                    c.angle.len(),
                    c.w.len(),
                    c.t.len()
                ]
                .into_iter()
                .chain([c.m.len(), c.im.len(), c.ii.len(), c.r.len()])
                .all(|l| l == n),
                "a chunk's slices are of one length"
            );
            Self {
                x: c.x.as_mut_ptr().cast(),
                v: c.v.as_mut_ptr().cast(),
                f: c.f.as_mut_ptr().cast(),
                angle: c.angle.as_mut_ptr(),
                w: c.w.as_mut_ptr(),
                t: c.t.as_mut_ptr(),
                m: c.m.as_ptr(),
                im: c.im.as_ptr(),
                ii: c.ii.as_ptr(),
                r: c.r.as_ptr(),
                b: c.b.as_mut_ptr().cast(),
                n,
            }
        }

        /// [`one`] for disc `k`.
        ///
        /// # Safety
        /// `k < self.n`.
        #[inline(always)]
        unsafe fn one<const KICK: bool>(&self, k: usize, p: &Pass, out: &mut Drifted) -> bool {
            // SAFETY: disc `k` of slices of length `n > k`, each element borrowed once; a
            // `DVec2` is two f64 and a `Body` eight (`repr(C)`).
            unsafe {
                let vec = |a: *mut f64| &mut *a.add(2 * k).cast::<DVec2>();
                one::<KICK>(
                    p,
                    [vec(self.x), vec(self.v), vec(self.f)],
                    [
                        &mut *self.angle.add(k),
                        &mut *self.w.add(k),
                        &mut *self.t.add(k),
                    ],
                    [
                        *self.m.add(k),
                        *self.im.add(k),
                        *self.ii.add(k),
                        *self.r.add(k),
                    ],
                    &mut *self.b.add(8 * k).cast::<Body>(),
                    out,
                )
            }
        }
    }

    /// The discs of `c` four at a time: [`one`] for each, with its operations in its order, so
    /// with its bits (`SPIN` for the pass's spin). A four with a fixed disc, or one at fault
    /// after the kick, and the last discs short of a four take [`one`] disc by disc.
    ///
    /// # Safety
    /// The processor must have AVX2.
    #[target_feature(enable = "avx2")]
    pub(super) unsafe fn drift4<const KICK: bool, const SPIN: bool>(
        c: Chunk,
        p: &Pass,
        out: &mut Drifted,
        first: &mut usize,
    ) {
        let c = Raw::new(c);
        let (n, whole) = (c.n, c.n - c.n % 4);
        let zero = _mm256_setzero_pd();
        let (h, dt) = (_mm256_set1_pd(p.h), _mm256_set1_pd(p.dt));
        let g = _mm256_setr_pd(p.gravity.x, p.gravity.y, p.gravity.x, p.gravity.y);
        let (max_speed2, per_radius) = (
            _mm256_set1_pd(p.bounds.max_speed2),
            _mm256_set1_pd(p.bounds.per_radius),
        );
        let (abs, inf) = (
            _mm256_castsi256_pd(_mm256_set1_epi64x(i64::MAX)),
            _mm256_set1_pd(f64::INFINITY),
        );
        let (mut drift2, mut pred2) = (zero, zero);
        for k in (0..whole).step_by(4) {
            // SAFETY: every read and write is of discs `k..k + 4`, with `k + 4 <= n`, of
            // slices of length `n` (`Raw::new`): disc `k`'s `DVec2` at `2 k`, its `Body` at
            // `8 k`. The instructions are AVX2, which the caller promises.
            unsafe {
                // Vectors of two discs each (x0 y0 x1 y1), and scalars of four.
                let (mut x0, mut x1) = (
                    _mm256_loadu_pd(c.x.add(2 * k)),
                    _mm256_loadu_pd(c.x.add(2 * k + 4)),
                );
                let (mut v0, mut v1) = (
                    _mm256_loadu_pd(c.v.add(2 * k)),
                    _mm256_loadu_pd(c.v.add(2 * k + 4)),
                );
                let (f0, f1) = (
                    _mm256_loadu_pd(c.f.add(2 * k)),
                    _mm256_loadu_pd(c.f.add(2 * k + 4)),
                );
                let (m, im) = (_mm256_loadu_pd(c.m.add(k)), _mm256_loadu_pd(c.im.add(k)));
                let r = _mm256_loadu_pd(c.r.add(k));
                let (mut w, t, ii) = if SPIN {
                    (
                        _mm256_loadu_pd(c.w.add(k)),
                        _mm256_loadu_pd(c.t.add(k)),
                        _mm256_loadu_pd(c.ii.add(k)),
                    )
                } else {
                    (zero, zero, zero)
                };
                let mut sound = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_GT_OQ>(im, zero)) == 0xF;
                if KICK && sound {
                    let ih = _mm256_mul_pd(im, h);
                    v0 = _mm256_add_pd(v0, _mm256_mul_pd(f0, pairs::<0x50>(ih)));
                    v1 = _mm256_add_pd(v1, _mm256_mul_pd(f1, pairs::<0xFA>(ih)));
                    if SPIN {
                        w = _mm256_add_pd(w, _mm256_mul_pd(t, _mm256_mul_pd(ii, h)));
                    } else {
                        w = _mm256_loadu_pd(c.w.add(k));
                    }
                    // `Bounds::faults`, lane by lane.
                    let v2 = in_order(_mm256_hadd_pd(_mm256_mul_pd(v0, v0), _mm256_mul_pd(v1, v1)));
                    let (xx, xy) = (
                        in_order(_mm256_unpacklo_pd(x0, x1)),
                        in_order(_mm256_unpackhi_pd(x0, x1)),
                    );
                    let sum = _mm256_add_pd(_mm256_add_pd(_mm256_add_pd(w, xx), xy), v2);
                    let finite = _mm256_cmp_pd::<_CMP_LT_OQ>(_mm256_and_pd(sum, abs), inf);
                    let reach = _mm256_mul_pd(per_radius, r);
                    let fast = _mm256_cmp_pd::<_CMP_GT_OQ>(v2, max_speed2);
                    let far = _mm256_cmp_pd::<_CMP_GT_OQ>(v2, _mm256_mul_pd(reach, reach));
                    sound = _mm256_movemask_pd(finite) == 0xF
                        && _mm256_movemask_pd(_mm256_or_pd(fast, far)) == 0;
                }
                if !sound {
                    // Nothing of these four is written yet.
                    for j in k..k + 4 {
                        if !c.one::<KICK>(j, p, out) {
                            *first = (*first).min(j);
                        }
                    }
                    continue;
                }
                let (a0, a1) = (
                    _mm256_mul_pd(f0, pairs::<0x50>(im)),
                    _mm256_mul_pd(f1, pairs::<0xFA>(im)),
                );
                v0 = _mm256_add_pd(v0, _mm256_mul_pd(a0, h));
                v1 = _mm256_add_pd(v1, _mm256_mul_pd(a1, h));
                x0 = _mm256_add_pd(x0, _mm256_mul_pd(v0, dt));
                x1 = _mm256_add_pd(x1, _mm256_mul_pd(v1, dt));
                let pv0 = _mm256_add_pd(v0, _mm256_mul_pd(a0, h));
                let pv1 = _mm256_add_pd(v1, _mm256_mul_pd(a1, h));
                let mut pw = zero;
                if SPIN {
                    let alpha = _mm256_mul_pd(t, ii);
                    w = _mm256_add_pd(w, _mm256_mul_pd(alpha, h));
                    let angle =
                        _mm256_add_pd(_mm256_loadu_pd(c.angle.add(k)), _mm256_mul_pd(w, dt));
                    _mm256_storeu_pd(c.angle.add(k), angle);
                    _mm256_storeu_pd(c.w.add(k), w);
                    pw = _mm256_add_pd(w, _mm256_mul_pd(alpha, h));
                }
                _mm256_storeu_pd(c.x.add(2 * k), x0);
                _mm256_storeu_pd(c.x.add(2 * k + 4), x1);
                _mm256_storeu_pd(c.v.add(2 * k), v0);
                _mm256_storeu_pd(c.v.add(2 * k + 4), v1);
                // The body force (every disc here moves) and no torque.
                _mm256_storeu_pd(c.f.add(2 * k), _mm256_mul_pd(g, pairs::<0x50>(m)));
                _mm256_storeu_pd(c.f.add(2 * k + 4), _mm256_mul_pd(g, pairs::<0xFA>(m)));
                _mm256_storeu_pd(c.t.add(k), zero);
                // The bodies: `pos, vel` from the two-disc vectors, `omega, radius, inv_mass,
                // 0` by a transpose of the four-disc ones.
                let b = c.b.add(8 * k);
                _mm256_storeu_pd(b, _mm256_permute2f128_pd::<0x20>(x0, pv0));
                _mm256_storeu_pd(b.add(8), _mm256_permute2f128_pd::<0x31>(x0, pv0));
                _mm256_storeu_pd(b.add(16), _mm256_permute2f128_pd::<0x20>(x1, pv1));
                _mm256_storeu_pd(b.add(24), _mm256_permute2f128_pd::<0x31>(x1, pv1));
                let (t0, t1) = (_mm256_unpacklo_pd(pw, r), _mm256_unpackhi_pd(pw, r));
                let (t2, t3) = (_mm256_unpacklo_pd(im, zero), _mm256_unpackhi_pd(im, zero));
                _mm256_storeu_pd(b.add(4), _mm256_permute2f128_pd::<0x20>(t0, t2));
                _mm256_storeu_pd(b.add(12), _mm256_permute2f128_pd::<0x20>(t1, t3));
                _mm256_storeu_pd(b.add(20), _mm256_permute2f128_pd::<0x31>(t0, t2));
                _mm256_storeu_pd(b.add(28), _mm256_permute2f128_pd::<0x31>(t1, t3));
                // The maxima need no order; `max(new, old)` is `new > old ? new : old`, which
                // leaves a NaN out, as the scalar select does.
                let dv = _mm256_hadd_pd(_mm256_mul_pd(v0, v0), _mm256_mul_pd(v1, v1));
                let dp = _mm256_hadd_pd(_mm256_mul_pd(pv0, pv0), _mm256_mul_pd(pv1, pv1));
                drift2 = _mm256_max_pd(dv, drift2);
                pred2 = _mm256_max_pd(dp, pred2);
            }
        }
        let (mut d, mut q) = ([0.0; 4], [0.0; 4]);
        // SAFETY: four f64 each; AVX, as above.
        unsafe {
            _mm256_storeu_pd(d.as_mut_ptr(), drift2);
            _mm256_storeu_pd(q.as_mut_ptr(), pred2);
        }
        for s in 0..4 {
            out.drift2 = if d[s] > out.drift2 { d[s] } else { out.drift2 };
            out.pred2 = if q[s] > out.pred2 { q[s] } else { out.pred2 };
        }
        for k in whole..n {
            // SAFETY: `k < n`.
            if !unsafe { c.one::<KICK>(k, p, out) } {
                *first = (*first).min(k);
            }
        }
    }

    /// Lanes `(a, a, b, b)` of four: `(0, 0, 1, 1)` with `0x50`, `(2, 2, 3, 3)` with `0xFA`,
    /// to scale two discs' vectors by a per-disc value.
    #[target_feature(enable = "avx2")]
    #[inline]
    fn pairs<const LANES: i32>(a: __m256d) -> __m256d {
        _mm256_permute4x64_pd::<LANES>(a)
    }

    /// Lanes `(0, 2, 1, 3)` as `(0, 1, 2, 3)`: the order of discs after a lane-wise pairing of
    /// two two-disc vectors (`hadd`, `unpacklo`, `unpackhi`).
    #[target_feature(enable = "avx2")]
    #[inline]
    fn in_order(a: __m256d) -> __m256d {
        _mm256_permute4x64_pd::<0xD8>(a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::discs::DiscInit;
    use rand_chacha::ChaCha8Rng;
    use rand_core::{Rng, SeedableRng};

    fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Two chunks and a ragged tail of random discs, one in 37 fixed, and at fault after the
    /// kick: disc 1029 (not a number) with `nan`, 1500 (too fast) with `fast`, 1900 (too far in
    /// a step) with `far`.
    fn discs([nan, fast, far]: [bool; 3]) -> Discs {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut d = Discs::default();
        for k in 0..2 * CHUNK + 7 {
            let mut u = |lo, hi| uniform(&mut rng, lo, hi);
            d.push(DiscInit {
                pos: DVec2::new(u(-1.0, 1.0), u(-1.0, 1.0)),
                vel: DVec2::new(u(-1.0, 1.0), u(-1.0, 1.0)),
                omega: u(-100.0, 100.0),
                angle: u(-3.0, 3.0),
                radius: u(0.5e-3, 1.5e-3),
                density: u(1000.0, 3000.0),
                material: 0,
                fixed: k % 37 == 5,
                layer: 0,
            });
            d.force[k] = DVec2::new(u(-1e-3, 1e-3), u(-1e-3, 1e-3));
            d.torque[k] = u(-1e-7, 1e-7);
        }
        if nan {
            d.force[1029] = DVec2::new(f64::NAN, 0.0);
        }
        if fast {
            // 235 to 6400 m/s after the kick, above the bound on speed (1e3 m/s), but less
            // than half of its (widened) radius in a step.
            d.force[1500] = DVec2::new(1e6, 0.0);
            d.radius[1500] = 1.0;
        }
        if far {
            // Within the bound on speed (1e3 m/s) but 100 m/s is 1 mm (a radius or more) in a
            // step.
            d.vel[1900] = DVec2::new(0.0, 100.0);
        }
        d
    }

    fn bits(d: &Discs, b: &[Body], out: &Drifted) -> Vec<u64> {
        let v2 = |v: &[DVec2]| v.iter().flat_map(|p| [p.x, p.y]).collect::<Vec<_>>();
        let mut all = [v2(&d.pos), v2(&d.vel), v2(&d.force)].concat();
        all.extend([&d.angle, &d.omega, &d.torque].into_iter().flatten());
        all.extend(b.iter().flat_map(|b| {
            [
                b.pos.x, b.pos.y, b.vel.x, b.vel.y, b.omega, b.radius, b.inv_mass, b._pad,
            ]
        }));
        all.extend([out.drift2, out.pred2]);
        let mut bits: Vec<u64> = all.iter().map(|x| x.to_bits()).collect();
        bits.push(out.fault.map_or(u64::MAX, |i| i as u64));
        bits
    }

    /// The four-disc drift gives the bits of the disc-by-disc one, with and without the kick
    /// and the spin, with fixed discs, discs at fault and a chunk's tail.
    #[test]
    fn the_avx2_drift_gives_the_bits_of_the_scalar_one() {
        if !cfg!(target_arch = "x86_64") || !use_avx2() {
            eprintln!("no AVX2 here: only the scalar drift runs");
            return;
        }
        let cases = [
            ([false; 3], None),
            ([true, true, true], Some(1029)),
            ([false, true, true], Some(1500)),
            ([false, false, true], Some(1900)),
        ];
        for (faults, first) in cases {
            for spin in [false, true] {
                let p = Pass {
                    gravity: DVec2::new(0.3, -9.81),
                    dt: 1e-5,
                    h: 0.5e-5,
                    spin,
                    bounds: Bounds::new(1e3, 0.5, 1e-5),
                };
                let run = |kick: bool, avx2: bool| {
                    let (mut d, mut b) = (discs(faults), Vec::new());
                    let out = if kick {
                        drift_pass::<true>(&mut d, &mut b, &p, avx2)
                    } else {
                        drift_pass::<false>(&mut d, &mut b, &p, avx2)
                    };
                    (bits(&d, &b, &out), out.fault)
                };
                for kick in [false, true] {
                    let (avx, fault) = run(kick, true);
                    let (scalar, _) = run(kick, false);
                    let case = format!("faults {faults:?}, kick {kick}, spin {spin}");
                    assert_eq!(fault, first.filter(|_| kick), "{case}");
                    assert!(avx == scalar, "{case}");
                }
            }
        }
    }
}
