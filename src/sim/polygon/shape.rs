//! A rigid convex polygon: its validation, area, centroid, second moment and bounding radius.
//!
//! The vertices are kept in the body frame, about the centroid, counter-clockwise. A polygon is
//! a prism of unit thickness, as a disc is a cylinder: `m = rho A`, `I = rho J` with `J` the
//! polar second moment of area about the centroid.

use glam::DVec2;
use thiserror::Error;

/// Why a list of vertices is not a convex polygon. Vertex and edge indices are those of the
/// list given (edge `k` runs from vertex `k` to vertex `k + 1`, the last one back to vertex 0).
#[derive(Clone, Debug, Error, PartialEq)]
pub enum PolygonError {
    /// Fewer than three vertices.
    #[error("a polygon needs at least 3 vertices, got {count}")]
    TooFewVertices {
        /// How many were given.
        count: usize,
    },
    /// More vertices than a particle's contacts can name ([`MAX_VERTICES`]).
    #[error("a polygon particle has at most {max} vertices, got {count}")]
    TooManyVertices {
        /// How many were given.
        count: usize,
        /// The limit.
        max: usize,
    },
    /// A coordinate is NaN or infinite.
    #[error("vertex {index} has a coordinate that is not a finite number")]
    NonFinite {
        /// The vertex.
        index: usize,
    },
    /// Two consecutive vertices coincide (to rounding of the polygon's size).
    #[error("edge {index} has zero length (vertices {index} and the next coincide)")]
    ZeroLengthEdge {
        /// The edge.
        index: usize,
    },
    /// Two edges that do not share a vertex cross or touch.
    #[error("the polygon intersects itself: edges {first} and {second} meet")]
    SelfIntersecting {
        /// One edge.
        first: usize,
        /// The other.
        second: usize,
    },
    /// The vertices enclose no area (all on one line).
    #[error("the polygon is degenerate: its vertices enclose no area")]
    Degenerate,
    /// The vertices run clockwise.
    #[error("the vertices run clockwise; give them counter-clockwise")]
    Clockwise,
    /// A vertex lies on the straight line through its neighbours.
    #[error("vertex {index} is collinear with its neighbours (remove it)")]
    Collinear {
        /// The vertex.
        index: usize,
    },
    /// A vertex turns right: the polygon is not convex there.
    #[error("the polygon is not convex at vertex {index}")]
    NonConvex {
        /// The reflex vertex.
        index: usize,
    },
    /// The rounding radius is not a positive finite number.
    #[error("the rounding radius {rounding} must be a positive finite number")]
    BadRounding {
        /// The value given.
        rounding: f64,
    },
    /// The rounding radius leaves no core: it is too large for the polygon.
    #[error("the rounding radius {rounding} leaves no core inside the polygon (too large)")]
    RoundingTooLarge {
        /// The value given.
        rounding: f64,
    },
}

/// Most vertices a polygon particle may have: contacts name a vertex in 16 bits, and the
/// validation's self-intersection check is quadratic. Grains have a few to a few tens.
pub const MAX_VERTICES: usize = 1024;

/// Relative tolerance on lengths (of the polygon's size) below which an edge is of zero length:
/// a few hundred ulps, so that only coincident points up to rounding are refused.
const LENGTH_TOL: f64 = 1e-12;
/// Sine of the turning angle below which a vertex counts as collinear with its neighbours.
/// Rounding of coordinates of order 1 gives sines of 1e-16; 1e-10 still refuses the vertex
/// that a user or a clipping left in the middle of a straight edge.
pub(crate) const COLLINEAR_SIN: f64 = 1e-10;

/// `a x b`, the z component of the cross product.
#[inline]
pub(crate) fn cross(a: DVec2, b: DVec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Whether the closed segments `a`-`b` and `c`-`d` share a point (exact orientation signs).
fn segments_meet(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> bool {
    let o1 = cross(b - a, c - a);
    let o2 = cross(b - a, d - a);
    let o3 = cross(d - c, a - c);
    let o4 = cross(d - c, b - c);
    if o1 * o2 < 0.0 && o3 * o4 < 0.0 {
        return true;
    }
    // Touching or collinear overlap: a zero orientation with the point inside the other
    // segment's bounding box.
    let on = |p: DVec2, q: DVec2, r: DVec2| {
        r.x >= p.x.min(q.x) && r.x <= p.x.max(q.x) && r.y >= p.y.min(q.y) && r.y <= p.y.max(q.y)
    };
    (o1 == 0.0 && on(a, b, c))
        || (o2 == 0.0 && on(a, b, d))
        || (o3 == 0.0 && on(c, d, a))
        || (o4 == 0.0 && on(c, d, b))
}

/// Checks that `points` is a convex polygon, counter-clockwise, with no zero-length edge, no
/// collinear vertex and no self-intersection.
pub fn validate(points: &[DVec2]) -> Result<(), PolygonError> {
    let n = points.len();
    if n < 3 {
        return Err(PolygonError::TooFewVertices { count: n });
    }
    if n > MAX_VERTICES {
        return Err(PolygonError::TooManyVertices {
            count: n,
            max: MAX_VERTICES,
        });
    }
    if let Some(index) = points.iter().position(|p| !p.is_finite()) {
        return Err(PolygonError::NonFinite { index });
    }
    let scale = points
        .iter()
        .map(|p| p.distance(points[0]))
        .fold(0.0, f64::max);
    let next = |k: usize| (k + 1) % n;
    for k in 0..n {
        if points[k].distance(points[next(k)]) <= LENGTH_TOL * scale {
            return Err(PolygonError::ZeroLengthEdge { index: k });
        }
    }
    // Edges that share no vertex must not meet. O(n^2), for polygons of a few to a few hundred
    // vertices; the check runs once per polygon, at construction.
    for i in 0..n {
        for j in i + 2..n {
            if i == 0 && j == n - 1 {
                continue;
            }
            if segments_meet(points[i], points[next(i)], points[j], points[next(j)]) {
                return Err(PolygonError::SelfIntersecting {
                    first: i,
                    second: j,
                });
            }
        }
    }
    let twice_area: f64 = (0..n)
        .map(|k| cross(points[k] - points[0], points[next(k)] - points[0]))
        .sum();
    if twice_area.abs() <= LENGTH_TOL * scale * scale {
        return Err(PolygonError::Degenerate);
    }
    if twice_area < 0.0 {
        return Err(PolygonError::Clockwise);
    }
    for k in 0..n {
        let prev = points[(k + n - 1) % n];
        let (e0, e1) = (points[k] - prev, points[next(k)] - points[k]);
        let turn = cross(e0, e1);
        if turn.abs() <= COLLINEAR_SIN * e0.length() * e1.length() {
            return Err(PolygonError::Collinear { index: k });
        }
        if turn < 0.0 {
            return Err(PolygonError::NonConvex { index: k });
        }
    }
    Ok(())
}

/// Area, centroid and polar second moment about the centroid of a simple counter-clockwise
/// polygon, by the shoelace sums (Green's theorem on each edge's triangle with the origin).
/// Coordinates are first taken about vertex 0, then about the centroid, so that a polygon far
/// from the origin keeps its digits.
pub fn properties(points: &[DVec2]) -> (f64, DVec2, f64) {
    let n = points.len();
    let p0 = points[0];
    let (mut a2, mut c6) = (0.0, DVec2::ZERO);
    for k in 0..n {
        let (p, q) = (points[k] - p0, points[(k + 1) % n] - p0);
        let c = cross(p, q);
        a2 += c;
        c6 += (p + q) * c;
    }
    let area = 0.5 * a2;
    let centroid = p0 + c6 / (3.0 * a2);
    let mut j12 = 0.0;
    for k in 0..n {
        let (p, q) = (points[k] - centroid, points[(k + 1) % n] - centroid);
        j12 += cross(p, q) * (p.dot(p) + p.dot(q) + q.dot(q));
    }
    (area, centroid, j12 / 12.0)
}

/// A rigid convex polygon in its body frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Polygon {
    vertices: Vec<DVec2>,
    area: f64,
    second_moment: f64,
    radius: f64,
}

impl Polygon {
    /// The polygon with these world vertices, and its centroid in the world (the position of
    /// the body whose angle is then zero). Refuses anything but a convex counter-clockwise
    /// polygon (see [`PolygonError`]).
    pub fn from_world(points: &[DVec2]) -> Result<(Self, DVec2), PolygonError> {
        validate(points)?;
        let (area, centroid, second_moment) = properties(points);
        let vertices: Vec<DVec2> = points.iter().map(|&p| p - centroid).collect();
        let radius = vertices.iter().map(|v| v.length()).fold(0.0, f64::max);
        Ok((
            Self {
                vertices,
                area,
                second_moment,
                radius,
            },
            centroid,
        ))
    }

    /// The polygon whose body-frame vertices are `points` (about its centroid, as
    /// [`Polygon::vertices`] gives them), kept as they are: area and second moment are computed
    /// from these very numbers, so a polygon saved by its body-frame vertices reopens with the
    /// same bits. Refuses what [`Polygon::from_world`] refuses.
    pub fn from_body(points: &[DVec2]) -> Result<Self, PolygonError> {
        validate(points)?;
        let (area, _, second_moment) = properties(points);
        let radius = points.iter().map(|v| v.length()).fold(0.0, f64::max);
        Ok(Self {
            vertices: points.to_vec(),
            area,
            second_moment,
            radius,
        })
    }

    /// The regular polygon of `sides` sides and circumradius `radius`, one vertex on the body
    /// x axis.
    pub fn regular(sides: usize, radius: f64) -> Result<Self, PolygonError> {
        let points: Vec<DVec2> = (0..sides)
            .map(|k| DVec2::from_angle(std::f64::consts::TAU * k as f64 / sides as f64) * radius)
            .collect();
        Self::from_world(&points).map(|(p, _)| p)
    }

    /// Vertices in the body frame, about the centroid, counter-clockwise.
    pub fn vertices(&self) -> &[DVec2] {
        &self.vertices
    }

    /// Area (m^2; the volume of the prism of unit thickness).
    pub fn area(&self) -> f64 {
        self.area
    }

    /// Polar second moment of area about the centroid, `J = int r^2 dA` (m^4): the moment of
    /// inertia per unit density of the prism of unit thickness.
    pub fn second_moment(&self) -> f64 {
        self.second_moment
    }

    /// Radius of the bounding circle about the centroid (m): what the broad phase sees.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// Mass `rho A` (kg) at density `density` (kg/m^3).
    pub fn mass(&self, density: f64) -> f64 {
        density * self.area
    }

    /// Moment of inertia `rho J` (kg m^2) about the centroid at density `density`.
    pub fn inertia(&self, density: f64) -> f64 {
        density * self.second_moment
    }

    /// Perimeter (m).
    pub fn perimeter(&self) -> f64 {
        let n = self.vertices.len();
        (0..n)
            .map(|k| self.vertices[k].distance(self.vertices[(k + 1) % n]))
            .sum()
    }

    /// The vertices in the world for the centroid at `position` and the body turned by `angle`
    /// (rad, counter-clockwise), written into `out` (cleared first).
    pub fn world_vertices(&self, position: DVec2, angle: f64, out: &mut Vec<DVec2>) {
        to_world(&self.vertices, position, angle, out);
    }
}

/// `points` (body frame) placed at `position` and turned by `angle`, into `out` (cleared).
pub fn to_world(points: &[DVec2], position: DVec2, angle: f64, out: &mut Vec<DVec2>) {
    let rot = DVec2::from_angle(angle);
    out.clear();
    out.extend(points.iter().map(|&v| position + rot.rotate(v)));
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{PI, TAU};

    fn v(x: f64, y: f64) -> DVec2 {
        DVec2::new(x, y)
    }

    /// Relative rounding of the shoelace sums: a few ulps per term, n terms.
    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs().max(1e-300)
    }

    #[test]
    fn triangle_against_closed_forms() {
        // Right triangle with legs 3 and 4, translated far from the origin to check the
        // shift about vertex 0 keeps the digits.
        let o = v(1.0e3, -2.0e3);
        let pts = [o, o + v(3.0, 0.0), o + v(0.0, 4.0)];
        let (p, c) = Polygon::from_world(&pts).unwrap();
        assert!(close(p.area(), 6.0, 1e-13));
        assert!((c - (o + v(1.0, 4.0 / 3.0))).length() < 1e-12);
        // Triangle about its centroid: J = A (a^2 + b^2 + c^2) / 36.
        let j = 6.0 * (9.0 + 16.0 + 25.0) / 36.0;
        assert!(close(p.second_moment(), j, 1e-11), "{}", p.second_moment());
        assert_eq!(p.mass(2.0), 12.0);
    }

    #[test]
    fn squares_and_rectangles() {
        for &(a, b) in &[(1.0, 1.0), (2.0, 0.5), (1e-3, 3e-3)] {
            let pts = [v(0.0, 0.0), v(a, 0.0), v(a, b), v(0.0, b)];
            let (p, c) = Polygon::from_world(&pts).unwrap();
            assert!(close(p.area(), a * b, 1e-14));
            assert!((c - v(a / 2.0, b / 2.0)).length() < 1e-15 * (a + b));
            // J = A (a^2 + b^2) / 12.
            assert!(close(
                p.second_moment(),
                a * b * (a * a + b * b) / 12.0,
                1e-14
            ));
            assert!(close(p.radius(), 0.5 * a.hypot(b), 1e-15));
            assert!(close(p.perimeter(), 2.0 * (a + b), 1e-15));
        }
    }

    #[test]
    fn regular_polygons() {
        for n in 3..40 {
            let r = 0.7;
            let p = Polygon::regular(n, r).unwrap();
            let s = (TAU / n as f64).sin();
            let c = (TAU / n as f64).cos();
            assert!(close(p.area(), 0.5 * n as f64 * r * r * s, 1e-14));
            // n triangles of apex angle 2 pi / n about the centre: J = (n R^4 / 12) s (2 + c).
            let j = n as f64 * r.powi(4) / 12.0 * s * (2.0 + c);
            assert!(close(p.second_moment(), j, 1e-14), "n {n}");
            assert!(close(p.radius(), r, 1e-15));
        }
        // Many sides: the disc, A = pi R^2, J = pi R^4 / 2, short by (2 pi / n)^2 / 6 and
        // (2 pi / n)^2 / 3 to leading order.
        let p = Polygon::regular(1000, 1.0).unwrap();
        let a2 = (TAU / 1000.0).powi(2);
        assert!(close(p.area(), PI * (1.0 - a2 / 6.0), 1e-9));
        assert!(close(p.second_moment(), PI / 2.0 * (1.0 - a2 / 3.0), 1e-9));
    }

    /// An irregular convex polygon against its fan of triangles, each with its own closed form
    /// `J = A (a^2 + b^2 + c^2) / 36` moved to the polygon's centroid by the parallel axis
    /// theorem: a computation that shares nothing with the shoelace sums.
    #[test]
    fn irregular_polygon_by_triangles() {
        let pts = [
            v(0.3, -0.2),
            v(2.1, 0.1),
            v(3.0, 1.4),
            v(2.2, 2.9),
            v(0.4, 2.5),
            v(-0.6, 1.1),
        ];
        let (p, c) = Polygon::from_world(&pts).unwrap();
        let inner = pts.iter().copied().sum::<DVec2>() / pts.len() as f64;
        let mut tris = Vec::new();
        for k in 0..pts.len() {
            let (a, b) = (pts[k], pts[(k + 1) % pts.len()]);
            let area = 0.5 * cross(a - inner, b - inner);
            let cen = (inner + a + b) / 3.0;
            let sq = (a - inner).length_squared()
                + (b - a).length_squared()
                + (inner - b).length_squared();
            tris.push((area, cen, area * sq / 36.0));
        }
        let area: f64 = tris.iter().map(|t| t.0).sum();
        let cen = tris.iter().map(|t| t.1 * t.0).sum::<DVec2>() / area;
        let j: f64 = tris
            .iter()
            .map(|t| t.2 + t.0 * (t.1 - cen).length_squared())
            .sum();
        assert!(close(p.area(), area, 1e-14));
        assert!((c - cen).length() < 1e-14);
        assert!(
            close(p.second_moment(), j, 1e-14),
            "{} {j}",
            p.second_moment()
        );
        // The body-frame vertices are about the centroid: their area-weighted first moment
        // vanishes.
        let (_, c0, _) = properties(p.vertices());
        assert!(c0.length() < 1e-15);
    }

    #[test]
    fn world_vertices_turn_and_move() {
        let p = Polygon::regular(4, 1.0).unwrap();
        let mut out = Vec::new();
        p.world_vertices(v(2.0, 3.0), PI / 2.0, &mut out);
        assert!((out[0] - v(2.0, 4.0)).length() < 1e-15);
        assert!((out[1] - v(1.0, 3.0)).length() < 1e-15);
    }

    #[test]
    fn bad_polygons_are_refused_with_the_reason() {
        use PolygonError::*;
        let sq = [v(0.0, 0.0), v(1.0, 0.0), v(1.0, 1.0), v(0.0, 1.0)];
        assert_eq!(validate(&sq[..2]), Err(TooFewVertices { count: 2 }));
        let many: Vec<DVec2> = (0..2000)
            .map(|k| DVec2::from_angle(TAU * k as f64 / 2000.0))
            .collect();
        assert!(matches!(validate(&many), Err(TooManyVertices { .. })));
        assert_eq!(
            validate(&[v(0.0, 0.0), v(1.0, f64::NAN), v(0.0, 1.0)]),
            Err(NonFinite { index: 1 })
        );
        assert_eq!(
            validate(&[v(0.0, 0.0), v(1.0, 0.0), v(1.0, 0.0), v(0.0, 1.0)]),
            Err(ZeroLengthEdge { index: 1 })
        );
        let cw: Vec<DVec2> = sq.iter().rev().copied().collect();
        assert_eq!(validate(&cw), Err(Clockwise));
        assert_eq!(
            validate(&[v(0.0, 0.0), v(1.0, 0.0), v(2.0, 0.0)]),
            Err(Degenerate)
        );
        // A vertex in the middle of the bottom edge.
        assert_eq!(
            validate(&[
                v(0.0, 0.0),
                v(0.5, 0.0),
                v(1.0, 0.0),
                v(1.0, 1.0),
                v(0.0, 1.0)
            ]),
            Err(Collinear { index: 1 })
        );
        // An arrow head: reflex at vertex 2.
        assert_eq!(
            validate(&[
                v(0.0, 0.0),
                v(2.0, 0.0),
                v(1.0, 0.5),
                v(2.0, 2.0),
                v(0.0, 2.0)
            ]),
            Err(NonConvex { index: 2 })
        );
        // A bow tie and a pentagram (every turn to the left, yet it winds twice).
        assert!(matches!(
            validate(&[v(0.0, 0.0), v(1.0, 1.0), v(1.0, 0.0), v(0.0, 1.0)]),
            Err(SelfIntersecting { .. })
        ));
        let star: Vec<DVec2> = (0..5)
            .map(|k| DVec2::from_angle(TAU * (2 * k) as f64 / 5.0))
            .collect();
        assert!(matches!(validate(&star), Err(SelfIntersecting { .. })));
        assert!(validate(&sq).is_ok());
        // The message names the element's fault.
        assert_eq!(
            NonConvex { index: 2 }.to_string(),
            "the polygon is not convex at vertex 2"
        );
    }
}
