//! The drift of [`super::drift`] four discs at a time, in AVX2 registers: the same operations
//! as [`kick_and_drift`] in the same order, so the same bits. Apart from the algorithm, in `mod.rs`.

use super::{Chunk, Drifted, Pass, kick_and_drift};
use crate::sim::particles::Body;
use crate::sim::simd::Avx2;
use glam::DVec2;
use std::arch::x86_64::*;

/// A chunk's slices as pointers to their first f64, all read and written through these
/// (so that no reborrow of a slice invalidates them), and their one length.
struct Raw {
    x: *mut f64,
    v: *mut f64,
    f: *mut f64,
    angle: *mut f64,
    omega: *mut f64,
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
                c.omega.len(),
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
            omega: c.omega.as_mut_ptr(),
            t: c.t.as_mut_ptr(),
            m: c.m.as_ptr(),
            im: c.im.as_ptr(),
            ii: c.ii.as_ptr(),
            r: c.r.as_ptr(),
            b: c.b.as_mut_ptr().cast(),
            n,
        }
    }

    /// [`kick_and_drift`] for disc `k`.
    ///
    /// # Safety
    /// `k < self.n`.
    #[inline(always)]
    unsafe fn kick_and_drift<const KICK: bool>(
        &self,
        k: usize,
        p: &Pass,
        out: &mut Drifted,
    ) -> bool {
        // SAFETY: disc `k` of slices of length `n > k`, each element borrowed once; a
        // `DVec2` is two f64 and a `Body` eight (`repr(C)`).
        unsafe {
            let vec = |a: *mut f64| &mut *a.add(2 * k).cast::<DVec2>();
            kick_and_drift::<KICK>(
                p,
                [vec(self.x), vec(self.v), vec(self.f)],
                [
                    &mut *self.angle.add(k),
                    &mut *self.omega.add(k),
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

/// The discs of `c` four at a time: [`kick_and_drift`] for each, with its operations in its
/// order, so with its bits (`SPIN` for the pass's spin). A four with a fixed disc, or one at
/// fault after the kick, and the last discs short of a four take [`kick_and_drift`] disc by
/// disc.
///
/// Long on purpose: the body of the loop is one sequence of register operations (loads, the
/// kick and its checks, the drift, the stores, the bodies' transpose) in the order of
/// [`kick_and_drift`]'s; cut into functions, the four discs' vectors would pass through memory
/// between them.
#[target_feature(enable = "avx2")]
pub(super) fn drift4<const KICK: bool, const SPIN: bool>(
    avx2: Avx2,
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
        // `8 k`. The instructions are AVX2, which the token proves.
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
            let (mut omega, t, ii) = if SPIN {
                (
                    _mm256_loadu_pd(c.omega.add(k)),
                    _mm256_loadu_pd(c.t.add(k)),
                    _mm256_loadu_pd(c.ii.add(k)),
                )
            } else {
                (zero, zero, zero)
            };
            let mut sound = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_GT_OQ>(im, zero)) == 0xF;
            if KICK && sound {
                let ih = _mm256_mul_pd(im, h);
                v0 = _mm256_add_pd(v0, _mm256_mul_pd(f0, pairs::<0x50>(avx2, ih)));
                v1 = _mm256_add_pd(v1, _mm256_mul_pd(f1, pairs::<0xFA>(avx2, ih)));
                if SPIN {
                    omega = _mm256_add_pd(omega, _mm256_mul_pd(t, _mm256_mul_pd(ii, h)));
                } else {
                    omega = _mm256_loadu_pd(c.omega.add(k));
                }
                // `Bounds::faults`, lane by lane.
                let v2 = in_order(
                    avx2,
                    _mm256_hadd_pd(_mm256_mul_pd(v0, v0), _mm256_mul_pd(v1, v1)),
                );
                let (xx, xy) = (
                    in_order(avx2, _mm256_unpacklo_pd(x0, x1)),
                    in_order(avx2, _mm256_unpackhi_pd(x0, x1)),
                );
                let sum = _mm256_add_pd(_mm256_add_pd(_mm256_add_pd(omega, xx), xy), v2);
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
                    if !c.kick_and_drift::<KICK>(j, p, out) {
                        *first = (*first).min(j);
                    }
                }
                continue;
            }
            let (a0, a1) = (
                _mm256_mul_pd(f0, pairs::<0x50>(avx2, im)),
                _mm256_mul_pd(f1, pairs::<0xFA>(avx2, im)),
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
                omega = _mm256_add_pd(omega, _mm256_mul_pd(alpha, h));
                let angle =
                    _mm256_add_pd(_mm256_loadu_pd(c.angle.add(k)), _mm256_mul_pd(omega, dt));
                _mm256_storeu_pd(c.angle.add(k), angle);
                _mm256_storeu_pd(c.omega.add(k), omega);
                pw = _mm256_add_pd(omega, _mm256_mul_pd(alpha, h));
            }
            _mm256_storeu_pd(c.x.add(2 * k), x0);
            _mm256_storeu_pd(c.x.add(2 * k + 4), x1);
            _mm256_storeu_pd(c.v.add(2 * k), v0);
            _mm256_storeu_pd(c.v.add(2 * k + 4), v1);
            // The body force (every disc here moves) and no torque.
            _mm256_storeu_pd(c.f.add(2 * k), _mm256_mul_pd(g, pairs::<0x50>(avx2, m)));
            _mm256_storeu_pd(c.f.add(2 * k + 4), _mm256_mul_pd(g, pairs::<0xFA>(avx2, m)));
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
    // SAFETY: four f64 each; AVX, proven by the token.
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
        if !unsafe { c.kick_and_drift::<KICK>(k, p, out) } {
            *first = (*first).min(k);
        }
    }
}

/// Lanes `(a, a, b, b)` of four: `(0, 0, 1, 1)` with `0x50`, `(2, 2, 3, 3)` with `0xFA`,
/// to scale two discs' vectors by a per-disc value.
#[target_feature(enable = "avx2")]
#[inline]
fn pairs<const LANES: i32>(_: Avx2, a: __m256d) -> __m256d {
    _mm256_permute4x64_pd::<LANES>(a)
}

/// Lanes `(0, 2, 1, 3)` as `(0, 1, 2, 3)`: the order of discs after a lane-wise pairing of
/// two two-disc vectors (`hadd`, `unpacklo`, `unpackhi`).
#[target_feature(enable = "avx2")]
#[inline]
fn in_order(_: Avx2, a: __m256d) -> __m256d {
    _mm256_permute4x64_pd::<0xD8>(a)
}
