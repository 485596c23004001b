//! The O(N^2) reference detector.

use super::{Candidates, DetectInput, near_discs, near_wall};

/// Every pair checked against every other: the reference the grid must agree with.
pub fn brute_force(input: &DetectInput, out: &mut Candidates) {
    out.clear();
    let n = input.pos.len();
    for i in 0..n {
        for j in i + 1..n {
            if near_discs(input, i, j) {
                out.discs.push([i as u32, j as u32]);
            }
        }
    }
    for i in 0..n {
        for (p, prim) in input.prims.iter().enumerate() {
            if input.active[p] && near_wall(input, i, &prim.shape) {
                out.walls.push([i as u32, p as u32]);
            }
        }
    }
}
