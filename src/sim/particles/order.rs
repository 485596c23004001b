//! The order of the discs in memory: along a Hilbert curve over a grid of cells, so that
//! discs close in space are close in the arrays.
//!
//! The pair loop reads both bodies of each pair of the Verlet list and adds to both discs'
//! forces. A scene drawn by a lattice or a generator lists its discs row by row: the
//! neighbours of a disc in the row above are a row's width of indices away, and once the
//! bodies of a row no longer fit in L1 (or L2) every such pair misses there. Along a Hilbert
//! curve the discs of a cell and of the cells around it are, but for the curve's seams, a few
//! indices apart whatever the width of the scene.

use glam::DVec2;

/// Most cells along each side of the grid: the curve's index of a cell then fits in 32 bits
/// a side. A scene wider than that many cells of the mean diameter (sparse discs far apart)
/// gets coarser cells, which only makes the order coarser.
const SIDE_MAX: u64 = 1 << 16;

/// The index along the Hilbert curve of order `side` (a power of two) of cell `(x, y)`,
/// `x, y < side` (the classic `xy2d`: each level picks the quadrant and turns the frame so
/// that consecutive indices are neighbouring cells).
fn hilbert(side: u64, mut x: u64, mut y: u64) -> u64 {
    let mut d = 0;
    let mut s = side / 2;
    while s > 0 {
        let rx = u64::from(x & s > 0);
        let ry = u64::from(y & s > 0);
        d += s * s * ((3 * rx) ^ ry);
        if ry == 0 {
            if rx == 1 {
                x = s - 1 - (x & (s - 1));
                y = s - 1 - (y & (s - 1));
            }
            std::mem::swap(&mut x, &mut y);
        }
        x &= s - 1;
        y &= s - 1;
        s /= 2;
    }
    d
}

/// The discs at `pos` (radii `radius`) in Hilbert order: `order[k]` is the disc that goes
/// k-th. The cells are squares of the mean diameter over the discs' bounding box; discs of one
/// cell keep their order (the sort is stable), so a scene already in that order stays as it
/// is. A position that is not finite goes last, in its own order.
pub fn hilbert_order(pos: &[DVec2], radius: &[f64]) -> Vec<u32> {
    let n = pos.len();
    let finite = |p: &DVec2| p.is_finite();
    let (lo, hi) = pos
        .iter()
        .filter(|p| finite(p))
        .fold((DVec2::INFINITY, DVec2::NEG_INFINITY), |(lo, hi), &p| {
            (lo.min(p), hi.max(p))
        });
    let mean_d = 2.0 * radius.iter().sum::<f64>() / n.max(1) as f64;
    let extent = (hi - lo).max_element();
    // Cells of the mean diameter, or coarser where that would pass SIDE_MAX a side.
    let cell = if mean_d.is_finite() && mean_d > 0.0 {
        mean_d.max(extent / (SIDE_MAX - 1) as f64)
    } else {
        extent / (SIDE_MAX - 1) as f64
    };
    let cells = if cell > 0.0 && extent.is_finite() {
        (extent / cell) as u64 + 1
    } else {
        1
    };
    let side = cells.next_power_of_two().min(SIDE_MAX);
    let key = |p: DVec2| -> u64 {
        if !p.is_finite() || cell <= 0.0 {
            return u64::MAX;
        }
        let c = ((p - lo) / cell).floor();
        let (x, y) = ((c.x as u64).min(side - 1), (c.y as u64).min(side - 1));
        hilbert(side, x, y)
    };
    let mut keyed: Vec<(u64, u32)> = pos
        .iter()
        .enumerate()
        .map(|(i, &p)| (key(p), i as u32))
        .collect();
    // The index breaks ties: the order does not depend on the sort's algorithm.
    keyed.sort_unstable();
    keyed.into_iter().map(|(_, i)| i).collect()
}

/// The inverse of the permutation `order` (`inverse[order[k]] = k`).
pub fn inverse(order: &[u32]) -> Vec<u32> {
    let mut inv = vec![0; order.len()];
    for (k, &i) in order.iter().enumerate() {
        inv[i as usize] = k as u32;
    }
    inv
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Consecutive indices of the curve are neighbouring cells, and every cell has one index:
    /// the properties the order's locality rests on.
    #[test]
    fn the_curve_visits_every_cell_once_by_steps_to_a_neighbour() {
        let side = 16;
        let mut at = vec![None; (side * side) as usize];
        for x in 0..side {
            for y in 0..side {
                let d = hilbert(side, x, y) as usize;
                assert!(at[d].is_none(), "cell index {d} given twice");
                at[d] = Some((x as i64, y as i64));
            }
        }
        let at: Vec<(i64, i64)> = at.into_iter().map(|c| c.expect("every index")).collect();
        for w in at.windows(2) {
            let step = (w[1].0 - w[0].0).abs() + (w[1].1 - w[0].1).abs();
            assert_eq!(step, 1, "{:?} to {:?}", w[0], w[1]);
        }
    }

    /// Rows of a lattice come out in blocks: the neighbour above a disc, a row's width away
    /// in the row order, is a few indices away along the curve for most discs.
    #[test]
    fn a_lattice_in_rows_comes_out_local() {
        let (cols, rows) = (256, 64);
        let pos: Vec<DVec2> = (0..cols * rows)
            .map(|k| DVec2::new((k % cols) as f64, (k / cols) as f64))
            .collect();
        let radius = vec![0.5; pos.len()];
        let order = hilbert_order(&pos, &radius);
        let inv = inverse(&order);
        let mut sorted = order.clone();
        sorted.sort_unstable();
        assert!(sorted.iter().enumerate().all(|(k, &i)| k as u32 == i));
        // The index distance to the disc above, in the row order `cols` for every disc.
        let mut gaps: Vec<u32> = (0..cols * (rows - 1))
            .map(|k| inv[k].abs_diff(inv[k + cols]))
            .collect();
        gaps.sort_unstable();
        let median = gaps[gaps.len() / 2];
        assert!(median < 16, "median gap {median} against {cols} in rows");
    }

    /// Positions that are not finite go last, and the rest keep a valid order.
    #[test]
    fn positions_not_finite_go_last() {
        let pos = vec![
            DVec2::new(f64::NAN, 0.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(0.0, 0.0),
        ];
        let order = hilbert_order(&pos, &[0.5; 3]);
        assert_eq!(order, vec![2, 1, 0]);
    }
}
