//! Hierarchical grid contact detection (Ogarko and Luding 2012, "A fast multilevel algorithm
//! for contact detection of arbitrarily polydisperse objects"), for rebuilding the Verlet
//! neighbour list.
//!
//! One grid with cells of the largest diameter, as in [`super::Nbs`], holds (Rmax/Rmin)^2
//! small discs per cell when sizes are mixed, and so does its cost per disc. Here the discs are
//! split by radius into levels, each with its own grid of cells of side `2 rmax + margin` for
//! its largest radius `rmax`, so that a cell holds O(1) discs of its level. A disc is checked
//! against its own level in NBS's half stencil (later discs of its own cell, and the cells
//! (i-1, j), (i-1, j-1), (i, j-1), (i+1, j-1)), and against every coarser level in the cells
//! its reach `r + rmax_L + margin` covers there, two or three a side (that reach is at most a
//! cell). Each pair is so seen once, a pair of two levels from its finer disc, and the work per
//! disc is a few O(1) cells per level above it instead of (Rmax/Rmin)^2.
//!
//! Radii are binned by quarter octaves, and `plan` groups the bins into levels by minimising a
//! model of the search cost (look-ups and pair tests) by dynamic programming. A look-up in a
//! coarser level costs as much as some 30 pair tests, so the plan is frugal: one level for a
//! continuous spread of sizes up to a ratio of about 5, two beyond that and for bidisperse
//! mixtures, more only for far wider spreads; the measured cost per disc stays within a
//! factor of 2 from ratio 1 to 50 (NBS: 30 to 300).
//!
//! One counting sort bins all discs of all levels (bucket offsets and disc indices, no per-cell
//! allocation, buffers kept between calls). A level's window is the bounding box of its disc
//! centres; when it holds at most `4 n + 64` cells for the level's `n` discs, the buckets are
//! its cells in row order. Otherwise (a sparse level spread over the packing, a disc thrown far
//! away) the cells keep their size but are hashed into `2n` to `4n` buckets, and a bucket's
//! discs are filtered by their cell. Memory is so linear in N for any placement, and, cells
//! never growing, a cluster stays cheap when one of its discs flies off.
//!
//! Walls are mapped per level as NBS maps them: a segment is clipped to the level's window
//! grown by `rmax + margin` and cut into pieces no longer than a cell, an arc into chords grown
//! by their sagitta, and each piece's grown box is listed in the cells it covers; the
//! deduplicated (cell, primitive) list then checks the discs of each cell. A primitive of more
//! pieces than the level has discs is checked against each of them instead, which bounds the
//! work by the level's size. Planes are checked against every disc. Both lists are sorted by a
//! counting sort on the disc index and a sort of each disc's short run: linear too.

use super::{Candidates, DetectInput, near_discs, near_wall};
use crate::sim::walls::PrimShape;
use crate::sim::walls::geometry::clip_segment;
use glam::DVec2;
use std::mem::{swap, take};

/// Radii are binned by quarter octaves of `rmax / r`; levels are runs of bins.
const BINS_PER_OCTAVE: f64 = 4.0;
/// The most bins; anything finer than `rmax / 2^48` shares the last.
const MAX_BINS: usize = 192;
/// Cost of the cell look-ups of one disc in its own level, and in one coarser level, in units
/// of one pair test (fitted to `hgrid_cost_per_disc`).
const OWN_COST: f64 = 4.0;
const CROSS_COST: f64 = 32.0;
/// Area fraction assumed to estimate number densities.
const PACKING: f64 = 0.75;
/// Relative safety on cell sizes and reaches, so that rounding never loses a pair at reach.
const PAD: f64 = 1.0 + 1e-6;
/// Cell coordinates are clamped to `[0, FAR]`; clamping is monotone, so it never loses a pair.
/// (Beyond FAR cells, about 4e15, discs would share the last cell: slow, still exact.)
const FAR: f64 = (1u64 << 52) as f64;

/// A cell of a level: column and row from the level's lower-left corner.
type Cell = (i64, i64);

/// The hierarchical grid and its reusable buffers.
#[derive(Clone, Debug, Default)]
pub struct HGrid {
    levels: Vec<Level>,
    /// Bin, then level, then bucket of each disc.
    key: Vec<u32>,
    /// Start of each bucket in the slots, buckets of all levels in a row, plus the end.
    start: Vec<u32>,
    /// Discs sorted by bucket: index, cell, centre and radius of each.
    slots: Vec<u32>,
    slot_cell: Vec<Cell>,
    slot_pos: Vec<DVec2>,
    slot_radius: Vec<f64>,
    /// (cell, primitive) of every wall piece listed in a level.
    wall_cells: Vec<(i64, i64, u32)>,
    /// Scratch of the final counting sort.
    count: Vec<u32>,
    tmp: Vec<[u32; 2]>,
    /// Tests replace `CROSS_COST`, to get many levels (0) or one (infinity).
    #[cfg(test)]
    cross_cost: Option<f64>,
}

/// One size class and its grid.
#[derive(Clone, Copy, Debug, Default)]
struct Level {
    /// Bounding box of the level's disc centres.
    lo: DVec2,
    hi: DVec2,
    /// Largest radius in the level.
    rmax: f64,
    /// Cell side, at least `2 rmax + margin`.
    cell: f64,
    /// Its inverse: cells are found by one product.
    inv: f64,
    /// Columns and rows of a dense level, 0 for a hashed one.
    nx: i64,
    ny: i64,
    /// Hashed level: the row stride, odd and near 0.618 of the (power of two, at least 64)
    /// bucket count, so that row `y` starts at bucket `y stride` and no two cells within 3
    /// of each other share a bucket.
    stride: u64,
    /// First bucket and bucket count.
    first: usize,
    buckets: usize,
    /// Number of discs.
    discs: usize,
}

impl Level {
    #[inline]
    fn dense(&self) -> bool {
        self.nx > 0
    }

    #[inline]
    fn coord(&self, x: f64, lo: f64) -> i64 {
        // No disc has a negative coordinate, so clamping at 0 (monotone: no pair is lost)
        // lets truncation floor, without the libm call of f64::floor on baseline x86-64.
        ((x - lo) * self.inv).clamp(0.0, FAR) as i64
    }

    #[inline]
    fn cell_of(&self, p: DVec2) -> Cell {
        (self.coord(p.x, self.lo.x), self.coord(p.y, self.lo.y))
    }

    /// Bucket of cell `(x, y)` of a hashed level, from the level's first.
    #[inline]
    fn hash(&self, x: i64, y: i64) -> usize {
        ((y as u64).wrapping_mul(self.stride).wrapping_add(x as u64) & (self.buckets as u64 - 1))
            as usize
    }

    /// Bucket of a disc's cell (inside the grid of a dense level).
    #[inline]
    fn bucket(&self, (x, y): Cell) -> usize {
        self.first
            + if self.dense() {
                (y * self.nx + x) as usize
            } else {
                self.hash(x, y)
            }
    }
}

/// Bin of a disc of radius `r`, 0 for the largest radius `rmax`: `BINS_PER_OCTAVE log2(rmax /
/// r)`, the logarithm taken as exponent plus mantissa (monotone, exact on powers of 2, cheap).
/// A NaN radius is in bin 0, a zero one in the last.
#[inline]
fn bin(rmax: f64, r: f64) -> usize {
    let x = rmax / r;
    if x.is_nan() || x < 1.0 {
        return 0;
    }
    let bits = x.to_bits();
    let mantissa = (bits & ((1 << 52) - 1)) as f64 / (1u64 << 52) as f64;
    let log2 = ((bits >> 52) & 0x7ff) as f64 - 1023.0 + mantissa;
    ((log2 * BINS_PER_OCTAVE) as usize).min(MAX_BINS - 1)
}

/// Count and largest radius of the discs in one bin.
#[derive(Clone, Copy, Default)]
struct Bin {
    discs: usize,
    rmax: f64,
}

/// Groups the bins (coarse first) into levels: returns their number and each bin's level. The
/// grouping minimises a model of the search cost by dynamic programming over the nonempty bins:
/// a level of `n` discs of largest radius `R`, with cells `c = 2 R + margin` and a density
/// `rho = n / area`, costs each of its discs `OWN_COST + 4.5 c^2 rho` (the half stencil), and
/// each finer disc, of radius up to `r`, `CROSS_COST + (2 (r + R + margin) + c)^2 rho` (the
/// cells its reach covers).
fn plan(bins: &[Bin; MAX_BINS], area: f64, margin: f64, cross: f64) -> (usize, [u32; MAX_BINS]) {
    let mut used = [0; MAX_BINS];
    let mut u = 0;
    for b in (0..MAX_BINS).filter(|&b| bins[b].discs > 0) {
        used[u] = b;
        u += 1;
    }
    let used = &used[..u];
    let total: usize = used.iter().map(|&b| bins[b].discs).sum();
    // best[k]: cost of the first k used bins; cut[k]: where the last of their levels starts.
    let (mut best, mut cut) = ([0.0; MAX_BINS + 1], [0; MAX_BINS + 1]);
    let mut before = 0;
    for j in 0..u {
        before += bins[used[j]].discs;
        let finer = (total - before) as f64;
        let r = used.get(j + 1).map_or(0.0, |&b| bins[b].rmax);
        best[j + 1] = f64::INFINITY;
        let mut n = 0;
        for i in (0..=j).rev() {
            n += bins[used[i]].discs;
            let big = bins[used[i]].rmax;
            let (c, rho) = (2.0 * big + margin, n as f64 / area);
            let reach = 2.0 * (r + big + margin) + c;
            let cost =
                n as f64 * (OWN_COST + 4.5 * c * c * rho) + finer * (cross + reach * reach * rho);
            // Degenerate radii (zero, infinite) give NaN or infinite costs: one level then.
            if best[i] + cost < best[j + 1] {
                (best[j + 1], cut[j + 1]) = (best[i] + cost, i);
            }
        }
    }
    // Walk the cuts back from the finest bin, then number the levels coarse first.
    let (mut level_of, mut levels, mut k) = ([0; MAX_BINS], 0, u);
    while k > 0 {
        used[cut[k]..k].iter().for_each(|&b| level_of[b] = levels);
        (levels, k) = (levels + 1, cut[k]);
    }
    for &b in used {
        level_of[b] = levels - 1 - level_of[b];
    }
    (levels as usize, level_of)
}

impl HGrid {
    /// An empty detector; buffers grow on first use and are kept.
    pub fn new() -> Self {
        Self::default()
    }

    /// Every candidate of `input` (the same set as [`super::brute_force`]): disc-disc pairs
    /// `[i, j]`, `i < j`, and disc-primitive pairs `[disc, primitive]` for active primitives,
    /// written into `out` (cleared first), both lists sorted ascending, without duplicates.
    pub fn detect(&mut self, input: &DetectInput, out: &mut Candidates) {
        out.clear();
        let n = input.pos.len();
        if n == 0 {
            return;
        }
        self.build(input);
        // The exact tests read the discs in slot order, where neighbours sit close in memory;
        // same values, same helpers, so the same answers as brute force.
        let (pos, radius) = (take(&mut self.slot_pos), take(&mut self.slot_radius));
        let sorted = DetectInput {
            pos: &pos,
            radius: &radius,
            ..*input
        };
        self.disc_pairs(&sorted, out);
        self.wall_pairs(input, &sorted, out);
        (self.slot_pos, self.slot_radius) = (pos, radius);
        sort_pairs(&mut out.discs, n, &mut self.count, &mut self.tmp);
        sort_pairs(&mut out.walls, n, &mut self.count, &mut self.tmp);
    }

    /// Sorts discs into levels, lays each level's grid and bins all discs by one counting sort.
    /// Long for the three passes of that one counting sort, which share its counts.
    fn build(&mut self, input: &DetectInput) {
        let n = input.pos.len();
        let rmax = input.radius.iter().copied().fold(0.0, f64::max);
        // Bins by radius, then levels from them.
        let mut bins = [Bin::default(); MAX_BINS];
        let mut area = 0.0;
        self.key.clear();
        for &r in input.radius {
            let b = bin(rmax, r);
            bins[b].discs += 1;
            bins[b].rmax = bins[b].rmax.max(r);
            area += std::f64::consts::PI * r * r;
            self.key.push(b as u32);
        }
        #[cfg(not(test))]
        let cross = CROSS_COST;
        #[cfg(test)]
        let cross = self.cross_cost.unwrap_or(CROSS_COST);
        let (levels, level_of) = plan(&bins, area / PACKING, input.margin, cross);
        self.levels.clear();
        self.levels.resize(levels, Level::default());
        for (i, k) in self.key.iter_mut().enumerate() {
            *k = level_of[*k as usize];
            let (lv, p) = (&mut self.levels[*k as usize], input.pos[i]);
            (lv.lo, lv.hi) = if lv.discs == 0 {
                (p, p)
            } else {
                (lv.lo.min(p), lv.hi.max(p))
            };
            lv.rmax = lv.rmax.max(input.radius[i]);
            lv.discs += 1;
        }
        let mut first = 0;
        for lv in &mut self.levels {
            lv.cell = (2.0 * lv.rmax + input.margin) * PAD;
            if lv.cell.is_nan() || lv.cell <= 0.0 {
                // Discs of zero reach meet nothing on their own level: any cell will do.
                lv.cell = 1.0;
            }
            lv.inv = 1.0 / lv.cell;
            // The discs' cells, counted by the very function that will find them.
            let (nx, ny) = lv.cell_of(lv.hi);
            let (nx, ny) = ((nx + 1) as f64, (ny + 1) as f64);
            if nx * ny <= (4 * lv.discs).max(64) as f64 {
                (lv.nx, lv.ny) = (nx as i64, ny as i64);
                lv.buckets = (lv.nx * lv.ny) as usize;
            } else {
                lv.buckets = (2 * lv.discs).next_power_of_two().max(64);
                lv.stride = (lv.buckets as f64 * 0.618_034) as u64 | 1;
            }
            lv.first = first;
            first += lv.buckets;
        }
        // Counting sort by bucket; filled backwards so each bucket runs in increasing index.
        self.start.clear();
        self.start.resize(first + 1, 0);
        for i in 0..n {
            let lv = &self.levels[self.key[i] as usize];
            let b = lv.bucket(lv.cell_of(input.pos[i]));
            self.key[i] = b as u32;
            self.start[b] += 1;
        }
        for b in 1..first {
            self.start[b] += self.start[b - 1];
        }
        self.start[first] = n as u32;
        self.slots.resize(n, 0);
        self.slot_cell.resize(n, (0, 0));
        self.slot_pos.resize(n, DVec2::ZERO);
        self.slot_radius.resize(n, 0.0);
        for i in (0..n).rev() {
            let b = self.key[i] as usize;
            let lv = self.levels.partition_point(|l| l.first <= b) - 1;
            let s = &mut self.start[b];
            *s -= 1;
            let s = *s as usize;
            self.slots[s] = i as u32;
            self.slot_cell[s] = self.levels[lv].cell_of(input.pos[i]);
            self.slot_pos[s] = input.pos[i];
            self.slot_radius[s] = input.radius[i];
        }
    }

    /// Calls `f` with the slot of each disc of level `lv` in cells `x0..=x1` of row `y`.
    #[inline]
    fn row(&self, lv: &Level, y: i64, x0: i64, x1: i64, mut f: impl FnMut(usize)) {
        if lv.dense() {
            let (x0, x1) = (x0.max(0), x1.min(lv.nx - 1));
            if !(0..lv.ny).contains(&y) || x0 > x1 {
                return;
            }
            // A row of a dense level is one run of slots.
            let b = lv.first + (y * lv.nx) as usize;
            (self.start[b + x0 as usize] as usize..self.start[b + x1 as usize + 1] as usize)
                .for_each(f);
            return;
        }
        let mut run = |b0: usize, x0: i64, x1: i64| {
            let (s0, s1) = (
                self.start[lv.first + b0],
                self.start[lv.first + b0 + (x1 - x0) as usize + 1],
            );
            for s in s0 as usize..s1 as usize {
                let (x, yy) = self.slot_cell[s];
                if yy == y && (x0..=x1).contains(&x) {
                    f(s);
                }
            }
        };
        // Consecutive cells of a row have consecutive buckets, up to the wrap.
        let b0 = lv.hash(x0, y);
        if b0 + ((x1 - x0) as usize) < lv.buckets {
            run(b0, x0, x1);
        } else {
            for x in x0..=x1 {
                run(lv.hash(x, y), x, x);
            }
        }
    }

    fn disc_pairs(&self, sorted: &DetectInput, out: &mut Candidates) {
        let mut pair = |s: usize, t: usize| {
            if near_discs(sorted, s, t) {
                let (i, j) = (self.slots[s], self.slots[t]);
                out.discs.push([i.min(j), i.max(j)]);
            }
        };
        for (k, lv) in self.levels.iter().enumerate() {
            for b in lv.first..lv.first + lv.buckets {
                let end = self.start[b + 1] as usize;
                for s in self.start[b] as usize..end {
                    // NBS's half stencil: the later discs of the own cell, the cell on the left
                    // and the three below, so each pair of the level is seen once.
                    let (x, y) = self.slot_cell[s];
                    for t in s + 1..end {
                        if lv.dense() || self.slot_cell[t] == (x, y) {
                            pair(s, t);
                        }
                    }
                    self.row(lv, y, x - 1, x - 1, |t| pair(s, t));
                    self.row(lv, y - 1, x - 1, x + 1, |t| pair(s, t));
                    // Every coarser level, over the cells the disc's reach covers there.
                    let (p, r) = (sorted.pos[s], sorted.radius[s]);
                    for up in &self.levels[..k] {
                        let h = DVec2::splat((r + up.rmax + sorted.margin) * PAD);
                        let (bl, bh) = (p - h, p + h);
                        if bh.cmplt(up.lo).any() || bl.cmpgt(up.hi).any() {
                            continue;
                        }
                        let (a, z) = (up.cell_of(bl), up.cell_of(bh));
                        for y in a.1..=z.1 {
                            self.row(up, y, a.0, z.0, |t| pair(s, t));
                        }
                    }
                }
            }
        }
    }

    fn wall_pairs(&mut self, input: &DetectInput, sorted: &DetectInput, out: &mut Candidates) {
        for (p, prim) in input.prims.iter().enumerate() {
            if input.active[p] && matches!(prim.shape, PrimShape::Plane { .. }) {
                for i in 0..input.pos.len() {
                    if near_wall(input, i, &prim.shape) {
                        out.walls.push([i as u32, p as u32]);
                    }
                }
            }
        }
        for k in 0..self.levels.len() {
            let lv = self.levels[k];
            self.map_walls(sorted, &lv, out);
            self.wall_cells.sort_unstable();
            self.wall_cells.dedup();
            for &(x, y, p) in &self.wall_cells {
                let shape = &input.prims[p as usize].shape;
                self.row(&lv, y, x, x, |s| {
                    if near_wall(sorted, s, shape) {
                        out.walls.push([self.slots[s], p]);
                    }
                });
            }
        }
    }

    /// Lists the pieces of every segment and arc in the cells of level `lv`; a primitive with
    /// more pieces than the level has discs is checked against each disc at once instead.
    fn map_walls(&mut self, sorted: &DetectInput, lv: &Level, out: &mut Candidates) {
        self.wall_cells.clear();
        let grow = (lv.rmax + sorted.margin) * PAD;
        let (lo, hi) = (lv.lo - DVec2::splat(grow), lv.hi + DVec2::splat(grow));
        let level_slots = self.start[lv.first] as usize..self.start[lv.first + lv.buckets] as usize;
        for (p, prim) in sorted.prims.iter().enumerate() {
            // The primitive as `length` and a point at each fraction of it; an arc's pieces
            // are chords, which miss it by at most their sagitta.
            let (length, seg, arc) = match prim.shape {
                _ if !sorted.active[p] => continue,
                PrimShape::Plane { .. } => continue,
                PrimShape::Segment { a, b } => {
                    let Some((t0, t1)) = clip_segment(a, b, lo, hi) else {
                        continue;
                    };
                    let (a, b) = (a.lerp(b, t0), a.lerp(b, t1));
                    (a.distance(b), (a, b), (DVec2::ZERO, 0.0, 0.0, 0.0))
                }
                PrimShape::Arc {
                    center,
                    radius,
                    start,
                    sweep,
                } => (
                    radius * sweep,
                    (DVec2::ZERO, DVec2::ZERO),
                    (center, radius, start, sweep),
                ),
            };
            let (p, pieces) = (p as u32, (length / lv.cell).ceil().max(1.0));
            if pieces > lv.discs as f64 {
                for s in level_slots.clone() {
                    if near_wall(sorted, s, &prim.shape) {
                        out.walls.push([self.slots[s], p]);
                    }
                }
                continue;
            }
            let (center, radius, start, sweep) = arc;
            let at = |t: f64| match prim.shape {
                PrimShape::Arc { .. } => center + DVec2::from_angle(start + sweep * t) * radius,
                _ => seg.0.lerp(seg.1, t),
            };
            let sag = DVec2::splat(radius * (1.0 - (0.5 * sweep / pieces).cos()) * PAD);
            for k in 0..pieces as usize {
                let (pa, pb) = (at(k as f64 / pieces), at((k + 1) as f64 / pieces));
                let (bl, bh) = (pa.min(pb) - sag, pa.max(pb) + sag);
                if bh.cmplt(lo).any() || bl.cmpgt(hi).any() {
                    continue;
                }
                // Every cell that the piece's box, grown by the reach, covers.
                let g = DVec2::splat(grow);
                let (a, z) = (lv.cell_of(bl - g), lv.cell_of(bh + g));
                for y in a.1..=z.1 {
                    self.wall_cells.extend((a.0..=z.0).map(|x| (x, y, p)));
                }
            }
        }
    }
}

/// Sorts `pairs` ascending, their first entries being below `n`: a counting sort on the first
/// entry, then a sort of each (short) run on the second.
fn sort_pairs(pairs: &mut Vec<[u32; 2]>, n: usize, count: &mut Vec<u32>, tmp: &mut Vec<[u32; 2]>) {
    count.clear();
    count.resize(n + 1, 0);
    for p in pairs.iter() {
        count[p[0] as usize + 1] += 1;
    }
    for k in 0..n {
        count[k + 1] += count[k];
    }
    tmp.clear();
    tmp.resize(pairs.len(), [0, 0]);
    for p in pairs.iter() {
        let c = &mut count[p[0] as usize];
        tmp[*c as usize] = *p;
        *c += 1;
    }
    swap(pairs, tmp);
    // count[k] is now the end of run k.
    let mut a = 0;
    for &b in &count[..n] {
        if b as usize > a + 1 {
            pairs[a..b as usize].sort_unstable();
        }
        a = b as usize;
    }
}

#[cfg(test)]
#[path = "hgrid_tests.rs"]
mod hgrid_tests;
