//! Clipping of convex polygons by half-planes (Sutherland-Hodgman, one plane at a time), the
//! inner parallel polygon (every edge moved inward by the same distance), and the clean-up
//! that clipping needs before a result is a valid polygon.

use super::shape::{COLLINEAR_SIN, cross};
use glam::DVec2;

/// Clips the convex polygon `poly` (counter-clockwise) to the half-plane `n . x <= d`, into
/// `out` (cleared first). A vertex on the line is kept once; the result may be empty.
pub fn clip_half_plane(poly: &[DVec2], n: DVec2, d: f64, out: &mut Vec<DVec2>) {
    out.clear();
    let m = poly.len();
    for k in 0..m {
        let (p, q) = (poly[k], poly[(k + 1) % m]);
        let (sp, sq) = (n.dot(p) - d, n.dot(q) - d);
        if sp <= 0.0 {
            out.push(p);
        }
        // The edge crosses the line strictly: add the crossing, interpolated from the end
        // farther from it so that the point lands on the line to rounding.
        if (sp < 0.0 && sq > 0.0) || (sp > 0.0 && sq < 0.0) {
            let t = sp / (sp - sq);
            out.push(p + (q - p) * t);
        }
    }
}

/// The polygon's inner parallel body at distance `h >= 0`: the points of `poly` at least `h`
/// from its boundary, i.e. `poly` clipped by each edge's half-plane moved inward by `h`.
/// Edges shorter than their corners need vanish; the result is empty when `h` reaches the
/// inradius. Cleaned with [`clean`] at `tol`.
pub fn offset_inward(poly: &[DVec2], h: f64, tol: f64) -> Vec<DVec2> {
    let m = poly.len();
    let mut cur = poly.to_vec();
    let mut next = Vec::with_capacity(m + 1);
    for k in 0..m {
        let (p, q) = (poly[k], poly[(k + 1) % m]);
        let e = q - p;
        let len = e.length();
        if len == 0.0 {
            continue;
        }
        // Outward normal of a counter-clockwise edge: the edge turned clockwise.
        let n = DVec2::new(e.y, -e.x) / len;
        clip_half_plane(&cur, n, n.dot(p) - h, &mut next);
        std::mem::swap(&mut cur, &mut next);
        if cur.is_empty() {
            break;
        }
    }
    clean(cur, tol)
}

/// Removes what clipping leaves that [`super::shape::validate`] refuses: vertices within
/// `tol` of the previous one (merged), and vertices collinear with their neighbours (or turning
/// right by rounding, which a clipped convex polygon can only do by a few ulps). Returns
/// fewer than 3 vertices when nothing with area is left.
pub fn clean(poly: Vec<DVec2>, tol: f64) -> Vec<DVec2> {
    // Merge near-coincident neighbours, including the last with the first.
    let mut out: Vec<DVec2> = Vec::with_capacity(poly.len());
    for &p in &poly {
        if out.last().is_none_or(|&l: &DVec2| l.distance(p) > tol) {
            out.push(p);
        }
    }
    while out.len() > 1 && out[0].distance(out[out.len() - 1]) <= tol {
        out.pop();
    }
    // Drop collinear vertices until none is left (each removal may make a neighbour so).
    loop {
        let n = out.len();
        if n < 3 {
            return out;
        }
        let flat = (0..n).find(|&k| {
            let (a, b, c) = (out[(k + n - 1) % n], out[k], out[(k + 1) % n]);
            let (e0, e1) = (b - a, c - b);
            cross(e0, e1) <= COLLINEAR_SIN * 10.0 * e0.length() * e1.length()
        });
        match flat {
            Some(k) => {
                out.remove(k);
            }
            None => break,
        }
    }
    out
}

/// Area of a counter-clockwise polygon (shoelace), about vertex 0.
pub fn area(poly: &[DVec2]) -> f64 {
    let n = poly.len();
    if n < 3 {
        return 0.0;
    }
    0.5 * (1..n - 1)
        .map(|k| cross(poly[k] - poly[0], poly[k + 1] - poly[0]))
        .sum::<f64>()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> Vec<DVec2> {
        vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(2.0, 0.0),
            DVec2::new(2.0, 1.0),
            DVec2::new(0.0, 1.0),
        ]
    }

    #[test]
    fn half_plane_cuts() {
        let mut out = Vec::new();
        // x <= 1.5: a 1.5 x 1 rectangle.
        clip_half_plane(&square(), DVec2::X, 1.5, &mut out);
        assert_eq!(out.len(), 4);
        assert!((area(&out) - 1.5).abs() < 1e-15);
        // Outside entirely.
        clip_half_plane(&square(), DVec2::X, -1.0, &mut out);
        assert!(out.is_empty());
        // Along an edge: unchanged.
        clip_half_plane(&square(), DVec2::X, 2.0, &mut out);
        assert_eq!(clean(out.clone(), 1e-12).len(), 4);
    }

    #[test]
    fn inner_parallel_body() {
        // A rectangle 2 x 1 moved in by h: (2 - 2h)(1 - 2h).
        let h = 0.1;
        let core = offset_inward(&square(), h, 1e-12);
        assert_eq!(core.len(), 4);
        assert!((area(&core) - 1.8 * 0.8).abs() < 1e-14);
        // At half the width it is a segment: nothing with area.
        assert!(offset_inward(&square(), 0.5, 1e-12).len() < 3);
    }

    #[test]
    fn clean_drops_duplicates_and_collinear() {
        let mut p = square();
        p.insert(1, DVec2::new(1.0, 0.0));
        p.insert(1, DVec2::new(1e-15, 0.0));
        let c = clean(p, 1e-12);
        assert_eq!(c.len(), 4);
        assert!(super::super::shape::validate(&c).is_ok());
    }
}
