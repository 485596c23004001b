//! The Verlet list: the pairs that may touch before the list is rebuilt, each with
//! its contact history.
//!
//! The list holds every disc-disc pair and every disc-primitive pair whose gap was below
//! `skin + margin` when it was built (by NBS or by the hierarchical grid, see
//! [`super`]). `travel` bounds how far any disc has moved since then (the sum over the
//! steps of the largest drift), `wall_travel` how far any wall point has. A pair missing from the
//! list had a gap of at least `cutoff`, so it is now at least `cutoff - 2 travel` apart
//! (two discs) or `cutoff - travel - wall_travel` (a disc and a wall); the list stays exact while
//! both bounds exceed the step's own `margin` (a gap that may close within the step), and is
//! rebuilt as soon as one does not. A static pile never rebuilds; a fast flow rebuilds every few
//! steps.
//!
//! Every step checks each listed pair against the same `margin` the per-step detector uses,
//! so the contacts, their order and the forces are the same to the bit whether the list is
//! rebuilt every step (`skin = 0`, the per-step NBS) or rarely.
//!
//! The history of a disc-disc contact (tangential spring, rolling moment, last normal force)
//! lives in the list, beside its pair: no search per step. A rebuild merges the old list into
//! the new one (both sorted by pair).

use super::contact::Contact;
use super::{Candidates, DetectInput, HGrid, Nbs};

/// One disc-disc pair of the list and its contact state. `damp, ft, normal_force, mr` follow one
/// another, for the pair loop's lanes to read them in one 256-bit load.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C)]
pub struct Link {
    /// The discs, `i < j`.
    pub i: u32,
    /// See `i`.
    pub j: u32,
    /// True when the pair was in contact at the last evaluation.
    pub touching: bool,
    /// Dashpot coefficient of the pair, `2 zeta sqrt(kn m*)` (N s/m): a constant of the pair.
    pub damp: f64,
    /// Tangential spring force (N).
    pub ft: f64,
    /// Normal force of the last evaluation (N).
    pub normal_force: f64,
    /// Rolling moment on `i` (N m).
    pub mr: f64,
}

// The state that `Link::state` reads as four f64.
const _: () = {
    assert!(std::mem::offset_of!(Link, ft) == std::mem::offset_of!(Link, damp) + 8);
    assert!(std::mem::offset_of!(Link, normal_force) == std::mem::offset_of!(Link, damp) + 16);
    assert!(std::mem::offset_of!(Link, mr) == std::mem::offset_of!(Link, damp) + 24);
};

impl Link {
    /// `damp, ft, normal_force, mr` as four f64, for the pair loop's 256-bit loads.
    #[inline(always)]
    pub(crate) fn state(&self) -> &[f64; 4] {
        let at = std::mem::offset_of!(Link, damp);
        // SAFETY: `Link` is `repr(C)` with the four f64 `damp, ft, normal_force, mr` in a row
        // (asserted above), 8-aligned, inside `self` and borrowed for as long as it.
        unsafe {
            &*std::ptr::from_ref(self)
                .cast::<u8>()
                .add(at)
                .cast::<[f64; 4]>()
        }
    }

    /// Forgets the contact (the pair stays listed). A link out of contact already holds no
    /// history, and is left unwritten.
    #[inline]
    pub fn release(&mut self) {
        if self.touching {
            self.touching = false;
            self.ft = 0.0;
            self.mr = 0.0;
            self.normal_force = 0.0;
        }
    }
}

/// The item of `items` (sorted by `key_of`) whose key is `key`, if any. Keys asked for come in
/// increasing order, so `cursor` only moves forward: a merge, linear in `items`.
#[inline]
pub(crate) fn merged<'a, T, K: PartialOrd>(
    items: &'a [T],
    cursor: &mut usize,
    key: K,
    key_of: impl Fn(&T) -> K,
) -> Option<&'a T> {
    while *cursor < items.len() && key_of(&items[*cursor]) < key {
        *cursor += 1;
    }
    items.get(*cursor).filter(|x| key_of(x) == key)
}

/// The part of the list that the four-lane kernel evaluates: the links within a narrower
/// cutoff than the list's ([`Near::next_cutoff`]), with the same bound on travel as the list.
/// A link left out was at least that far apart, so it stays out of the step's reach while
/// `2 travel + margin` stays below `cutoff`; the links are sifted again when it does not (or
/// after the list is rebuilt, or cut into other parts). A settled pile is then sifted only now
/// and then, and every step evaluates only the pairs near contact; a flow is sifted every few
/// steps.
///
/// The near links are copies, in the list's order, that carry their pairs' state while the
/// lists are live: the kernel then streams through them alone. The list's own copies are out
/// of date until [`Near::settle`] writes them back (before the list is rebuilt, restored or
/// sifted again); every link of the list left out of the near lists is out of contact.
#[derive(Clone, Debug, Default)]
pub struct Near {
    /// For each part of the pair loop (one on one thread), its links within `cutoff` at the
    /// last sift.
    pub(crate) lists: Vec<NearPart>,
    /// True while the near links hold their pairs' state.
    pub(crate) live: bool,
    /// The gap below which a link was taken at the last sift (m).
    pub(crate) cutoff: f64,
    /// Bound on any disc's displacement since the last sift (m).
    pub(crate) travel: f64,
    /// Bound on any disc's displacement in the last step (m).
    pub(crate) last_travel: f64,
    /// What the last sift was of (none before the first, or after a settle).
    pub(crate) key: Option<SiftKey>,
    /// Sifts so far.
    pub(crate) sifts: u64,
}

/// What a sift of the near lists was of: the list build it took its links from, cut into
/// that many parts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct SiftKey {
    /// The list build ([`Neighbours::builds`]).
    builds: u64,
    /// The parts of the pair loop.
    parts: usize,
}

/// One part's near links.
#[derive(Clone, Debug, Default)]
pub struct NearPart {
    /// The links, in the list's order.
    pub(crate) links: Vec<Link>,
    /// For each, its index in the part's share of the list.
    pub(crate) from: Vec<u32>,
    /// The index of the part's first link in the list.
    pub(crate) base: usize,
}

impl NearPart {
    /// After a sift that took room for `room` links (the part's share of the list, written
    /// without a branch on which are near): the room is kept for the next sift. Giving it back
    /// at every sift (`shrink_to_fit`) cost two reallocations and a copy of the near links per
    /// sift, every few steps in a flow. What it holds is bounded: the list is rebuilt with the
    /// near lists dropped ([`Neighbours::rebuild`]), so the room is at most the largest share
    /// of one list, some 50 bytes a link beside the list's own 48; and where it is more than
    /// twice this sift's share (the list cut into more parts, or shorter than it was) it goes
    /// back to the share.
    pub(crate) fn keep_room(&mut self, room: usize) {
        if self.links.capacity() > 2 * room {
            self.links.shrink_to(room);
        }
        if self.from.capacity() > 2 * room {
            self.from.shrink_to(room);
        }
    }
}

/// The near cutoff's width beyond the step's margin: what the discs would travel in
/// `NEAR_STEPS` steps at the speed of the last, so that a sift serves that many steps, between
/// `NEAR_SKIN_MIN` and `NEAR_SKIN_MAX` of the list's skin (a pile starting from rest would
/// otherwise be sifted at every step while it gathers speed).
pub const NEAR_STEPS: f64 = 16.0;
/// See [`NEAR_STEPS`].
pub const NEAR_SKIN_MIN: f64 = 0.01;
/// See [`NEAR_STEPS`].
pub const NEAR_SKIN_MAX: f64 = 0.125;

impl Near {
    /// True when the lists no longer cover every link within `margin`, or are not those of
    /// list build `builds` cut into `parts`.
    pub fn stale(&self, margin: f64, builds: u64, parts: usize) -> bool {
        self.key != Some(SiftKey { builds, parts })
            || may_close(2.0 * self.travel, margin, self.cutoff)
    }

    /// The cutoff of a sift now, for the step's `margin`, the setting's skin `base` and the
    /// list's `skin` (wider where the skin adapted to fast discs): at least `NEAR_SKIN_MIN`
    /// of `base` (of the list's skin, a slow flow under a wide list would evaluate ten times
    /// the pairs it needs), at most `NEAR_SKIN_MAX` of `skin`.
    pub fn next_cutoff(&self, margin: f64, base: f64, skin: f64) -> f64 {
        let lo = NEAR_SKIN_MIN * base.min(skin);
        margin + (2.0 * NEAR_STEPS * self.last_travel).clamp(lo, NEAR_SKIN_MAX * skin)
    }

    /// Starts a sift with gap `cutoff` of list build `builds`, into one near list per part of
    /// the list, the parts' first links at `bases`: writes the near links back into `links`
    /// (the list) first.
    pub(crate) fn sift(&mut self, links: &mut [Link], cutoff: f64, builds: u64, bases: &[usize]) {
        self.settle(links);
        self.lists.resize_with(bases.len(), NearPart::default);
        for (part, &base) in self.lists.iter_mut().zip(bases) {
            part.base = base;
        }
        self.cutoff = cutoff;
        self.travel = 0.0;
        self.key = Some(SiftKey {
            builds,
            parts: bases.len(),
        });
        self.live = true;
        self.sifts += 1;
    }

    /// Writes the near links' state back into `links` (the list), which is then whole again;
    /// the next step sifts anew.
    pub(crate) fn settle(&mut self, links: &mut [Link]) {
        if self.live {
            for part in &self.lists {
                for (l, &k) in part.links.iter().zip(&part.from) {
                    links[part.base + k as usize] = *l;
                }
            }
        }
        self.live = false;
        self.key = None;
    }

    /// The links in contact at the last evaluation, in the list's order, of `links` (the list)
    /// and these near lists.
    pub fn touching<'a>(&'a self, links: &'a [Link]) -> impl Iterator<Item = &'a Link> {
        let (near, all): (&[NearPart], &[Link]) = if self.live {
            (&self.lists, &[])
        } else {
            (&[], links)
        };
        near.iter()
            .flat_map(|p| &p.links)
            .chain(all)
            .filter(|l| l.touching)
    }
}

/// True when a gap of `cutoff`, closed by at most `closing` since it was measured, may now be
/// below `margin`: the list (or the near list) no longer holds every pair within reach.
fn may_close(closing: f64, margin: f64, cutoff: f64) -> bool {
    closing + margin > cutoff
}

/// The steps a list should serve before the discs' motion forces a rebuild: the adaptive
/// skin is `2 SKIN_STEPS v`, `v` the largest displacement of a disc in the last step (a list
/// lasts until a disc may have crossed half its skin). Counted (callgrind, the pile of
/// `pile_10k.data` collapsing and discharging, one thread): a step costs about 200
/// instructions per disc, a rebuild 1,300 at a skin of 0.1 diameter and 3,000 at 1.0, a sift
/// 26; so a list that serves 200 steps adds 2 to 3% to the step, where a skin of 0.1 diameter
/// rebuilt every 20 steps adds a third.
pub const SKIN_STEPS: f64 = 200.0;

/// Which broad phase builds the list.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Broad {
    /// Munjiza's NBS, cells of the largest diameter.
    #[default]
    Nbs,
    /// A hierarchy of grids, one per size class: flat in the size ratio.
    Hierarchical,
}

/// The list and the buffers that build it.
#[derive(Clone, Debug, Default)]
pub struct Neighbours {
    /// Disc-disc pairs, sorted by `(i, j)`.
    pub(crate) links: Vec<Link>,
    /// Disc-primitive candidate pairs `[disc, primitive]`, sorted.
    pub(crate) walls: Vec<[u32; 2]>,
    /// Gap below which a pair was listed at the last build (m).
    pub(crate) cutoff: f64,
    /// Bound on any disc's displacement since the last build (m).
    pub(crate) travel: f64,
    /// Bound on any wall point's displacement since the last build (m).
    pub(crate) wall_travel: f64,
    /// False until built, and after anything that changes the discs or the walls present.
    pub(crate) valid: bool,
    /// Rebuilds so far.
    pub(crate) builds: u64,
    /// The links near contact, for the four-lane kernel.
    pub(crate) near: Near,
    /// The skin of the last build (m): the setting's, or more where the discs move fast
    /// ([`Neighbours::skin_for`]).
    pub(crate) skin: f64,
    /// True to build with the setting's skin alone (the bench's fixed skins).
    pub(crate) fixed_skin: bool,
    cand: Candidates,
    nbs: Nbs,
    hgrid: HGrid,
}

impl Neighbours {
    /// The disc-disc pairs of the list, sorted by `(i, j)` (their history may be out of date
    /// while the near list is live: see [`Near`]).
    pub fn links(&self) -> &[Link] {
        &self.links
    }

    /// Rebuilds so far.
    pub fn builds(&self) -> u64 {
        self.builds
    }

    /// Sifts of the near list so far.
    pub fn sifts(&self) -> u64 {
        self.near.sifts
    }

    /// The links in the near lists at the last sift (all parts).
    pub fn near_links(&self) -> usize {
        self.near.lists.iter().map(|p| p.links.len()).sum()
    }

    /// The disc-disc pairs in contact at the last evaluation, in the list's order.
    pub fn touching(&self) -> impl Iterator<Item = &Link> {
        self.near.touching(&self.links)
    }

    /// True when the list no longer covers every pair within `margin`.
    pub fn stale(&self, margin: f64) -> bool {
        !self.valid
            || may_close(2.0 * self.travel, margin, self.cutoff)
            || may_close(self.travel + self.wall_travel, margin, self.cutoff)
    }

    /// The skin of a build now (m): `base` (the setting) where the discs are slow, up to `cap`
    /// where they move fast enough to cross it in fewer than [`SKIN_STEPS`] steps; `base`
    /// alone when it is 0 (detection every step) or the skin is fixed. The skin decides which
    /// pairs are listed, never a force: every listed pair is checked against the step's
    /// margin, so the contacts and the bits are the same whatever it is.
    pub fn skin_for(&self, base: f64, cap: f64) -> f64 {
        if self.fixed_skin || base <= 0.0 {
            return base;
        }
        (2.0 * SKIN_STEPS * self.near.last_travel).clamp(base, cap.max(base))
    }

    /// Counts a step in which no disc moved more than `travel`.
    pub(crate) fn moved(&mut self, travel: f64) {
        self.travel += travel;
        self.near.travel += travel;
        self.near.last_travel = travel;
    }

    /// Rebuilds the list with every pair within `skin + input.margin`, keeping the history of
    /// the pairs that stay. `damp` gives a new pair's dashpot coefficient, or `None` for a
    /// pair that cannot interact (two fixed discs).
    pub fn rebuild(
        &mut self,
        input: &DetectInput,
        skin: f64,
        broad: Broad,
        damp: impl Fn(u32, u32) -> Option<f64>,
    ) {
        self.near.settle(&mut self.links);
        // The near copies go while the old list and the new are both held (the peak of
        // memory); the next sift makes them anew.
        self.near.lists = Vec::new();
        let cutoff = skin + input.margin;
        let wide = DetectInput {
            margin: cutoff,
            ..*input
        };
        match broad {
            Broad::Nbs => self.nbs.detect(&wide, &mut self.cand),
            Broad::Hierarchical => self.hgrid.detect(&wide, &mut self.cand),
        }
        self.cand.sort();
        let old = std::mem::replace(&mut self.links, Vec::with_capacity(self.cand.discs.len()));
        let mut k = 0;
        for &[i, j] in &self.cand.discs {
            if let Some(l) = merged(&old, &mut k, (i, j), |l| (l.i, l.j)) {
                self.links.push(*l);
            } else if let Some(damp) = damp(i, j) {
                self.links.push(Link {
                    i,
                    j,
                    damp,
                    ..Link::default()
                });
            }
        }
        std::mem::swap(&mut self.walls, &mut self.cand.walls);
        self.cutoff = cutoff;
        self.skin = skin;
        self.travel = 0.0;
        self.wall_travel = 0.0;
        self.valid = true;
        self.builds += 1;
    }

    /// Takes over the history of saved contacts (sorted by pair), for the pairs listed.
    pub fn restore(&mut self, contacts: &[Contact]) {
        self.near.settle(&mut self.links);
        let mut k = 0;
        for l in &mut self.links {
            if let Some(c) = merged(contacts, &mut k, (l.i, l.j), |c| (c.i, c.j)) {
                *l = Link {
                    touching: true,
                    ft: c.ft,
                    mr: c.mr,
                    normal_force: c.normal_force,
                    ..*l
                };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The room of a sift stays for the next one of the same share, and goes back to the
    /// share once it is more than twice that.
    #[test]
    fn near_lists_keep_their_room_within_twice_the_share() {
        let mut part = NearPart::default();
        part.links.reserve_exact(1000);
        part.from.reserve_exact(1000);
        part.links.push(Link::default());
        part.from.push(0);
        part.keep_room(1000);
        assert!(part.links.capacity() >= 1000 && part.from.capacity() >= 1000);
        part.keep_room(600);
        assert!(
            part.links.capacity() >= 1000,
            "within twice the share: kept"
        );
        part.keep_room(100);
        assert!(part.links.capacity() < 1000 && part.links.capacity() >= 100);
        assert!(part.from.capacity() < 1000 && part.from.capacity() >= 100);
        assert_eq!(part.links.len(), 1, "the near links stay");
    }
}
