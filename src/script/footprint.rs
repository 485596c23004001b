//! The memory a script holds on the Rust side: the scene it builds (discs, walls with their
//! names and points, materials, a loaded or run state). Lua's allocator counts only the Lua
//! state, so forty walls sharing one 30 MiB name would take 1.2 GB outside it; the host counts
//! this footprint against the same `memory_bytes` limit, and gives Lua what is left.
//!
//! Counted after each `sand` call: the elements added since the last count (the usual case,
//! linear in what was added), or the whole scene when something shrank or was replaced.

use crate::scene::{
    ContactSpec, DiscSpec, GeneratorSpec, MaterialSpec, PairSpec, Scene, WallContactSpec, WallSpec,
    probes::ProbeSpec,
};
use std::mem::size_of;

/// The lengths of a scene's lists when it was last counted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Shape {
    materials: usize,
    pairs: usize,
    discs: usize,
    walls: usize,
    generators: usize,
    probes: usize,
    state: Option<(usize, usize)>,
}

impl Shape {
    fn of(s: &Scene) -> Self {
        Self {
            materials: s.materials.len(),
            pairs: s.pairs.len(),
            discs: s.discs.len(),
            walls: s.walls.len(),
            generators: s.generators.len(),
            probes: s.probes.len(),
            state: s
                .state
                .as_ref()
                .map(|st| (st.contacts.len(), st.wall_contacts.len())),
        }
    }
}

/// Bytes of a string's heap part, with the allocator's bookkeeping.
fn text(s: &str) -> usize {
    s.len() + 16
}

fn disc(d: &DiscSpec) -> usize {
    size_of::<DiscSpec>() + text(&d.material)
}

fn wall(w: &WallSpec) -> usize {
    size_of::<WallSpec>()
        + text(&w.material)
        + w.name.as_deref().map_or(0, text)
        + w.shape.points().map_or(0, |p| 16 * p.len() + 16)
}

fn generator(g: &GeneratorSpec) -> usize {
    size_of::<GeneratorSpec>() + text(&g.material)
}

fn pair(p: &PairSpec) -> usize {
    size_of::<PairSpec>() + text(&p.materials[0]) + text(&p.materials[1])
}

/// Bytes the whole of `s` holds (an estimate from below: the lists' spare capacity is left out).
pub fn scene_bytes(s: &Scene) -> usize {
    let materials: usize = s
        .materials
        .keys()
        .map(|k| text(k) + size_of::<MaterialSpec>() + 32)
        .sum();
    let state = s.state.as_ref().map_or(0, |st| {
        st.contacts.len() * size_of::<ContactSpec>()
            + st.wall_contacts.len() * size_of::<WallContactSpec>()
    });
    materials
        + s.pairs.iter().map(pair).sum::<usize>()
        + s.discs.iter().map(disc).sum::<usize>()
        + s.walls.iter().map(wall).sum::<usize>()
        + s.generators.iter().map(generator).sum::<usize>()
        + s.probes.len() * size_of::<ProbeSpec>()
        + state
}

/// The running count of a scene's bytes.
#[derive(Clone, Copy, Debug, Default)]
pub struct Footprint {
    shape: Shape,
    /// Bytes at the last count.
    pub bytes: usize,
    /// Bytes of the scene the host was given (the GUI's document): not the script's doing,
    /// and not charged to it.
    pub baseline: usize,
}

impl Footprint {
    /// The bytes charged to the script: those beyond the baseline.
    pub fn charged(&self) -> usize {
        self.bytes.saturating_sub(self.baseline)
    }

    /// Counts `s`, the scene given to the host, as the baseline.
    pub fn given(&mut self, s: &Scene) {
        self.recount(s);
        self.baseline = self.bytes;
    }

    /// Counts `s` afresh.
    pub fn recount(&mut self, s: &Scene) {
        self.shape = Shape::of(s);
        self.bytes = scene_bytes(s);
    }

    /// Brings the count up to date with `s`: adds the elements appended since the last count,
    /// or counts again when anything else changed.
    pub fn update(&mut self, s: &Scene) {
        let now = Shape::of(s);
        let old = self.shape;
        let grew_only = now.materials == old.materials
            && now.state == old.state
            && now.pairs >= old.pairs
            && now.discs >= old.discs
            && now.walls >= old.walls
            && now.generators >= old.generators
            && now.probes >= old.probes;
        if !grew_only {
            self.recount(s);
            return;
        }
        self.bytes += s.pairs[old.pairs..].iter().map(pair).sum::<usize>()
            + s.discs[old.discs..].iter().map(disc).sum::<usize>()
            + s.walls[old.walls..].iter().map(wall).sum::<usize>()
            + s.generators[old.generators..]
                .iter()
                .map(generator)
                .sum::<usize>()
            + (now.probes - old.probes) * size_of::<ProbeSpec>();
        self.shape = now;
    }
}
