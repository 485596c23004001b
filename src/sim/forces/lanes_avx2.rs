//! The four-lane pair loop compiled for AVX2 (`lanes.rs` holds the algorithm): the groups'
//! inputs read by 256-bit loads and turned into lanes by transposes, and, where the bodies
//! outgrow the caches, a software prefetch of the second discs' bodies.
//!
//! Every function here takes the [`Avx2`] token, the proof that the processor has AVX2; those
//! compiled for it (`#[target_feature(enable = "avx2")]`) are called in an `unsafe` block that
//! names the token.

use super::lanes::{Block, Inputs, Lanes, padded};
use super::pairs::{PairForce, PairInput, View};
use crate::sim::detect::neighbours::{Link, NearPart};
use crate::sim::simd::avx2::{Avx2, transpose};

/// How many links ahead the second disc's body is prefetched (16 to 32 is best here at 1e5 and
/// 1e6 discs; 128 is a fifth slower).
const PREFETCH_AHEAD: usize = 16;

/// Disc count from which the second discs' bodies are prefetched: 2 MB of bodies, past the
/// caches. Below it they are cached, and the prefetch costs about 3% of the pair loop.
const PREFETCH_FROM: usize = 1 << 15;

impl PairInput<'_> {
    /// [`Self::run_lanes`] with AVX2 instructions.
    #[target_feature(enable = "avx2")]
    pub(super) fn run_lanes_avx2(
        &self,
        avx2: Avx2,
        links: &mut [Link],
        near: &mut NearPart,
        sift: Option<f64>,
        emit: impl FnMut(usize, &Link, &PairForce),
    ) -> bool {
        self.run_lanes_any(Some(avx2), links, near, sift, emit)
    }

    /// The groups of four of `links` (a last group of fewer repeats its last link) evaluated
    /// into `out`, with the prefetch where the bodies outgrow the caches (the first discs'
    /// come in order, which the hardware prefetcher foresees; the second discs' are spread over
    /// two rows).
    #[target_feature(enable = "avx2")]
    pub(super) fn groups_avx2(&self, avx2: Avx2, v: &View, links: &[Link], out: &mut Block) {
        if v.bodies.len() >= PREFETCH_FROM {
            self.groups_avx2_with::<true>(avx2, v, links, out);
        } else {
            self.groups_avx2_with::<false>(avx2, v, links, out);
        }
    }

    /// [`Self::groups_avx2`], prefetching with `PREFETCH` (inlined into it, so compiled for
    /// AVX2).
    #[inline(always)]
    fn groups_avx2_with<const PREFETCH: bool>(
        &self,
        avx2: Avx2,
        v: &View,
        links: &[Link],
        out: &mut Block,
    ) {
        use std::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        let (whole, rest) = links.as_chunks::<4>();
        for (g, l) in whole.iter().enumerate() {
            if PREFETCH {
                let ahead = 4 * g + PREFETCH_AHEAD;
                for l in links.get(ahead..ahead + 4).unwrap_or(&[]) {
                    if let Some(b) = v.bodies.get(l.j as usize) {
                        // SAFETY: SSE, which every x86-64 has; a prefetch reads nothing.
                        unsafe { _mm_prefetch::<_MM_HINT_T0>(std::ptr::from_ref(b).cast()) };
                    }
                }
            }
            let l = l.each_ref();
            out.put(g, self.lanes_avx2(avx2, v, l), l, 15);
        }
        if let Some(l) = padded(rest) {
            out.put(
                whole.len(),
                self.lanes_avx2(avx2, v, l),
                l,
                (1 << rest.len()) - 1,
            );
        }
    }

    /// The lasting-contact law for the four links `l` with the inputs read by 256-bit loads (a
    /// disc's `pos, vel`, its `omega, radius, inv_mass`, a link's `damp, ft, normal_force`) and
    /// turned into lanes by transposes: the same operations on the same values as `lanes`.
    #[inline(always)]
    fn lanes_avx2(&self, avx2: Avx2, v: &View, l: [&Link; 4]) -> Lanes {
        // No closures over lanes here: a closure is not compiled for AVX2.
        let b = |k: u32| v.bodies[k as usize].halves();
        let (bi, bj) = (
            [b(l[0].i), b(l[1].i), b(l[2].i), b(l[3].i)],
            [b(l[0].j), b(l[1].j), b(l[2].j), b(l[3].j)],
        );
        let motion = [
            avx2.load(bi[0][0]) - avx2.load(bj[0][0]),
            avx2.load(bi[1][0]) - avx2.load(bj[1][0]),
            avx2.load(bi[2][0]) - avx2.load(bj[2][0]),
            avx2.load(bi[3][0]) - avx2.load(bj[3][0]),
        ];
        let own_i = [
            avx2.load(bi[0][1]),
            avx2.load(bi[1][1]),
            avx2.load(bi[2][1]),
            avx2.load(bi[3][1]),
        ];
        let own_j = [
            avx2.load(bj[0][1]),
            avx2.load(bj[1][1]),
            avx2.load(bj[2][1]),
            avx2.load(bj[3][1]),
        ];
        let link = [
            avx2.load(l[0].state()),
            avx2.load(l[1].state()),
            avx2.load(l[2].state()),
            avx2.load(l[3].state()),
        ];
        let [dx, dy, dvx, dvy] = transpose(motion);
        let [omega_i, ri, imi, _] = transpose(own_i);
        let [omega_j, rj, imj, _] = transpose(own_j);
        let [damp, ft_old, normal_force_old, _] = transpose(link);
        self.law4(
            avx2,
            Inputs {
                ri,
                rj,
                dx,
                dy,
                dvx,
                dvy,
                omega_i,
                omega_j,
                im: imi + imj,
                damp,
                ft_old,
                normal_force_old,
            },
        )
    }
}
