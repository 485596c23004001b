//! Munjiza's NBS ("no binary search") contact detection (Munjiza and Andrews 1998; Munjiza
//! 2004, section 3.8).
//!
//! Square cells of side `d` >= the largest diameter plus the margin cover the bounding box of
//! the disc centres. Discs are threaded into singly linked lists per row (`row_head`,
//! `row_next`: Munjiza's `B` and `Y`) and, for the current and the previous row only, per cell
//! (`cell_head[2]`, `cell_next`: `A` and `X`). Each cell is checked against itself and the
//! cells (i-1, j), (i-1, j-1), (i, j-1), (i+1, j-1), so every neighbouring pair is seen once.
//! Lists are cleared by looping over discs, never over cells, so time and memory are linear in
//! N whatever the packing.
//!
//! Walls are mapped into the same cells: each primitive is clipped to the window (SAND's four
//! cases: both ends inside, one inside, both outside but crossing, both outside and missing),
//! cut into pieces no longer than a cell, and each piece's bounding box, grown by the largest
//! radius plus the margin, is listed in the cells it covers. A disc is then checked only
//! against the primitives listed in its own cell. Planes are not mapped: each disc is checked
//! against every plane, a dot product, and against every arc too long to map.

use super::{Candidates, DetectInput, near_discs, near_wall};
use crate::sim::walls::PrimShape;
use crate::sim::walls::geometry::clip_segment;
use glam::DVec2;

const NONE: u32 = u32::MAX;

/// The NBS grid and its reusable buffers.
#[derive(Clone, Debug, Default)]
pub struct Nbs {
    row_head: Vec<u32>,
    row_next: Vec<u32>,
    cell_head: [Vec<u32>; 2],
    cell_next: Vec<u32>,
    col: Vec<u32>,
    row: Vec<u32>,
    /// (row, column, primitive) of every wall piece listed in a cell.
    wall_cells: Vec<(u32, u32, u32)>,
    planes: Vec<u32>,
}

/// The grid laid over the discs of one call.
#[derive(Clone, Copy, Debug)]
struct Grid {
    lo: DVec2,
    cell: f64,
    nx: u32,
    ny: u32,
}

impl Grid {
    fn new(pos: &[DVec2], min_cell: f64) -> Self {
        let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for p in pos {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        let extent = (hi - lo).max(DVec2::ZERO);
        // Memory stays linear in N: a window far larger than N cells (one disc thrown far away)
        // gets larger cells, never more of them.
        let cap = (2 * pos.len()).max(64) as f64;
        let cell = min_cell.max(extent.x / cap).max(extent.y / cap);
        let nx = (extent.x / cell).floor() as u32 + 1;
        let ny = (extent.y / cell).floor() as u32 + 1;
        Self { lo, cell, nx, ny }
    }

    /// Column of abscissa `x`, clamped to the grid. Clamping keeps neighbours neighbours
    /// (it is 1-Lipschitz on indices), so it never loses a pair.
    #[inline]
    fn col(&self, x: f64) -> u32 {
        let c = ((x - self.lo.x) / self.cell).floor();
        c.clamp(0.0, (self.nx - 1) as f64) as u32
    }

    #[inline]
    fn row(&self, y: f64) -> u32 {
        let r = ((y - self.lo.y) / self.cell).floor();
        r.clamp(0.0, (self.ny - 1) as f64) as u32
    }

    fn hi(&self) -> DVec2 {
        self.lo + DVec2::new(self.nx as f64, self.ny as f64) * self.cell
    }
}

impl Nbs {
    /// An empty detector; buffers grow on first use and are kept.
    pub fn new() -> Self {
        Self::default()
    }

    /// Finds every disc-disc and disc-primitive pair within the margin.
    pub fn detect(&mut self, input: &DetectInput, out: &mut Candidates) {
        out.clear();
        let n = input.pos.len();
        if n == 0 {
            return;
        }
        let rmax = input.radius.iter().copied().fold(0.0, f64::max);
        let grid = Grid::new(input.pos, 2.0 * rmax + input.margin);
        self.bin_discs(input, &grid);
        self.map_walls(input, &grid, rmax + input.margin);
        self.sweep(input, &grid, out);
        for &p in &self.planes {
            let shape = &input.prims[p as usize].shape;
            for i in 0..n {
                if near_wall(input, i, shape) {
                    out.walls.push([i as u32, p]);
                }
            }
        }
    }

    fn bin_discs(&mut self, input: &DetectInput, grid: &Grid) {
        let n = input.pos.len();
        self.row_head.clear();
        self.row_head.resize(grid.ny as usize, NONE);
        for h in &mut self.cell_head {
            h.clear();
            h.resize(grid.nx as usize, NONE);
        }
        self.row_next.resize(n, NONE);
        self.cell_next.resize(n, NONE);
        self.col.resize(n, 0);
        self.row.resize(n, 0);
        // Threaded in reverse so that each row list runs in increasing disc index.
        for i in (0..n).rev() {
            let p = input.pos[i];
            let (c, r) = (grid.col(p.x), grid.row(p.y));
            self.col[i] = c;
            self.row[i] = r;
            self.row_next[i] = self.row_head[r as usize];
            self.row_head[r as usize] = i as u32;
        }
    }

    fn map_walls(&mut self, input: &DetectInput, grid: &Grid, grow: f64) {
        self.wall_cells.clear();
        self.planes.clear();
        let lo = grid.lo - DVec2::splat(grow);
        let hi = grid.hi() + DVec2::splat(grow);
        for (p, prim) in input.prims.iter().enumerate() {
            if !input.active[p] {
                continue;
            }
            let p = p as u32;
            match prim.shape {
                PrimShape::Plane { .. } => self.planes.push(p),
                PrimShape::Segment { a, b } => {
                    let Some((t0, t1)) = clip_segment(a, b, lo, hi) else {
                        continue;
                    };
                    let (a, b) = (a + (b - a) * t0, a + (b - a) * t1);
                    let pieces = (a.distance(b) / grid.cell).ceil().max(1.0) as usize;
                    for k in 0..pieces {
                        let pa = a.lerp(b, k as f64 / pieces as f64);
                        let pb = a.lerp(b, (k + 1) as f64 / pieces as f64);
                        self.list_box(grid, pa.min(pb), pa.max(pb), grow, p);
                    }
                }
                PrimShape::Arc {
                    center,
                    radius,
                    start,
                    sweep,
                } => {
                    let pieces = (radius * sweep / grid.cell).ceil().max(1.0);
                    // An arc longer than the grid's perimeter in cells (one of radius 1e6 m, or
                    // 1e308) is checked against every disc, as a plane is: linear in N, where
                    // its pieces would be unbounded.
                    if pieces > 4.0 * (grid.nx as f64 + grid.ny as f64) + 64.0 {
                        self.planes.push(p);
                        continue;
                    }
                    let pieces = pieces as usize;
                    let step = sweep / pieces as f64;
                    // A piece's chord misses the arc by at most its sagitta.
                    let sag = radius * (1.0 - (0.5 * step).cos());
                    for k in 0..pieces {
                        let pa = center + DVec2::from_angle(start + step * k as f64) * radius;
                        let pb = center + DVec2::from_angle(start + step * (k + 1) as f64) * radius;
                        let (bl, bh) = (pa.min(pb), pa.max(pb));
                        if bh.x + sag < lo.x
                            || bl.x - sag > hi.x
                            || bh.y + sag < lo.y
                            || bl.y - sag > hi.y
                        {
                            continue;
                        }
                        self.list_box(grid, bl, bh, grow + sag, p);
                    }
                }
            }
        }
        self.wall_cells.sort_unstable();
        self.wall_cells.dedup();
    }

    /// Lists primitive `p` in every cell that the box `[bl, bh]` grown by `grow` covers.
    fn list_box(&mut self, grid: &Grid, bl: DVec2, bh: DVec2, grow: f64, p: u32) {
        let (c0, c1) = (grid.col(bl.x - grow), grid.col(bh.x + grow));
        let (r0, r1) = (grid.row(bl.y - grow), grid.row(bh.y + grow));
        for r in r0..=r1 {
            for c in c0..=c1 {
                self.wall_cells.push((r, c, p));
            }
        }
    }

    fn sweep(&mut self, input: &DetectInput, grid: &Grid, out: &mut Candidates) {
        let mut wall_at = 0usize;
        for r in 0..grid.ny {
            let cur = (r & 1) as usize;
            let prev = 1 - cur;
            let head = self.row_head[r as usize];
            // Thread this row's discs into its cell lists.
            let mut i = head;
            while i != NONE {
                let c = self.col[i as usize] as usize;
                self.cell_next[i as usize] = self.cell_head[cur][c];
                self.cell_head[cur][c] = i;
                i = self.row_next[i as usize];
            }
            let mut i = head;
            while i != NONE {
                let iu = i as usize;
                let c = self.col[iu] as usize;
                // Same cell: the discs after i in the cell list.
                let mut j = self.cell_next[iu];
                while j != NONE {
                    self.pair(input, iu, j as usize, out);
                    j = self.cell_next[j as usize];
                }
                if c > 0 {
                    self.cell_pairs(input, iu, self.cell_head[cur][c - 1], out);
                }
                if r > 0 {
                    for cc in c.saturating_sub(1)..=(c + 1).min(grid.nx as usize - 1) {
                        self.cell_pairs(input, iu, self.cell_head[prev][cc], out);
                    }
                }
                i = self.row_next[iu];
            }
            // Walls listed in this row's cells.
            while wall_at < self.wall_cells.len() && self.wall_cells[wall_at].0 < r {
                wall_at += 1;
            }
            while wall_at < self.wall_cells.len() && self.wall_cells[wall_at].0 == r {
                let (_, c, p) = self.wall_cells[wall_at];
                let shape = &input.prims[p as usize].shape;
                let mut j = self.cell_head[cur][c as usize];
                while j != NONE {
                    if near_wall(input, j as usize, shape) {
                        out.walls.push([j, p]);
                    }
                    j = self.cell_next[j as usize];
                }
                wall_at += 1;
            }
            // The previous row is done with: clear its cells by looping over its discs.
            if r > 0 {
                self.clear_row(r - 1, prev);
            }
        }
        self.clear_row(grid.ny - 1, ((grid.ny - 1) & 1) as usize);
        for i in 0..input.pos.len() {
            self.row_head[self.row[i] as usize] = NONE;
        }
    }

    fn clear_row(&mut self, r: u32, slot: usize) {
        let mut i = self.row_head[r as usize];
        while i != NONE {
            self.cell_head[slot][self.col[i as usize] as usize] = NONE;
            i = self.row_next[i as usize];
        }
    }

    #[inline]
    fn cell_pairs(&self, input: &DetectInput, i: usize, head: u32, out: &mut Candidates) {
        let mut j = head;
        while j != NONE {
            self.pair(input, i, j as usize, out);
            j = self.cell_next[j as usize];
        }
    }

    #[inline]
    fn pair(&self, input: &DetectInput, i: usize, j: usize, out: &mut Candidates) {
        if near_discs(input, i, j) {
            out.discs.push([i.min(j) as u32, i.max(j) as u32]);
        }
    }
}
