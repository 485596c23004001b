//! Walls (SAND's Wall family) and the primitive segments, arcs and planes they compile into.
//!
//! A wall is what the user draws: a segment (LWall), a polyline open or closed (PWall), a
//! circular arc (AWall) or an infinite plane (PlWall, a half-space). Contact detection and the
//! contact law see only primitives: a polyline becomes one segment primitive per side, with
//! links to its neighbours so that a disc on a joint feels one contact (see
//! [`polyline`]).

pub mod geometry;
pub mod polyline;
mod set;
pub mod spline;

pub use set::{Placed, WallSet};

use geometry::{Foot, arc_foot, plane_foot, segment_foot};
use glam::DVec2;

/// The geometry of a wall, in its reference position (at the start of its motion).
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// A straight segment from `a` to `b`, two-sided.
    Segment {
        /// First end.
        a: DVec2,
        /// Second end.
        b: DVec2,
    },
    /// A chain of segments through `points`; `closed` joins the last point to the first.
    Polyline {
        /// Vertices, at least two.
        points: Vec<DVec2>,
        /// True for a polygon.
        closed: bool,
    },
    /// A circular arc, counter-clockwise from angle `start` by `sweep` (0 < sweep <= 2 pi).
    Arc {
        /// Centre of the circle.
        center: DVec2,
        /// Radius of the circle.
        radius: f64,
        /// Start angle (rad).
        start: f64,
        /// Angular extent (rad).
        sweep: f64,
    },
    /// An infinite plane through `point` with unit outward `normal`; behind it is solid.
    Plane {
        /// A point on the plane.
        point: DVec2,
        /// Unit normal pointing into the free side.
        normal: DVec2,
    },
}

/// Prescribed rigid motion of a wall: a velocity and an angular velocity about a pivot that
/// moves with the wall, during the time window `[from, until)`; at rest outside it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motion {
    /// Translational velocity (m/s).
    pub velocity: DVec2,
    /// Angular velocity (rad/s), counter-clockwise.
    pub omega: f64,
    /// Pivot of the rotation, in the reference position.
    pub pivot: DVec2,
    /// Motion starts at this time (s).
    pub from: f64,
    /// Motion stops at this time (s).
    pub until: f64,
}

impl Motion {
    /// Seconds of motion done by time `t`.
    fn elapsed(&self, t: f64) -> f64 {
        (t.min(self.until) - self.from).max(0.0)
    }

    /// True when the wall moves at time `t`.
    pub fn is_moving(&self, t: f64) -> bool {
        t >= self.from && t < self.until
    }

    /// Maps a reference point to its position at time `t`.
    pub fn place(&self, x: DVec2, t: f64) -> DVec2 {
        let s = self.elapsed(t);
        self.pivot + self.velocity * s + DVec2::from_angle(self.omega * s).rotate(x - self.pivot)
    }

    /// Velocity at time `t` of the wall point now at `x`.
    pub fn velocity_at(&self, x: DVec2, t: f64) -> DVec2 {
        if !self.is_moving(t) {
            return DVec2::ZERO;
        }
        let pivot = self.pivot + self.velocity * self.elapsed(t);
        self.velocity + (x - pivot).perp() * self.omega
    }

    /// Rotation done by time `t`.
    pub fn angle(&self, t: f64) -> f64 {
        self.omega * self.elapsed(t)
    }
}

/// A wall as the core keeps it.
#[derive(Clone, Debug, PartialEq)]
pub struct Wall {
    /// Reference geometry.
    pub shape: Shape,
    /// Material index.
    pub material: u16,
    /// Prescribed motion, if any.
    pub motion: Option<Motion>,
    /// The wall exists from this time (s)...
    pub from: f64,
    /// ...until this time (s): a gate removed at `until`.
    pub until: f64,
}

impl Wall {
    /// A fixed wall present at all times.
    pub fn fixed(shape: Shape, material: u16) -> Self {
        Self {
            shape,
            material,
            motion: None,
            from: f64::NEG_INFINITY,
            until: f64::INFINITY,
        }
    }

    /// True when the wall exists at time `t`.
    pub fn is_present(&self, t: f64) -> bool {
        t >= self.from && t < self.until
    }

    /// The largest speed any point of the wall reaches during its motion (m/s), 0 for a wall
    /// that never moves. A rigid motion keeps each point's distance to the pivot, so the bound
    /// `|velocity| + |omega| max |x - pivot|` holds at every time. An infinite plane that
    /// rotates has no finite bound: its point is taken as the place that matters.
    pub fn speed_bound(&self) -> f64 {
        let Some(m) = &self.motion else {
            return 0.0;
        };
        if m.until <= m.from {
            return 0.0;
        }
        let far = |x: DVec2| (x - m.pivot).length();
        let reach = match &self.shape {
            Shape::Segment { a, b } => far(*a).max(far(*b)),
            Shape::Polyline { points, .. } => points.iter().map(|&p| far(p)).fold(0.0, f64::max),
            Shape::Arc { center, radius, .. } => far(*center) + radius,
            Shape::Plane { point, .. } => far(*point),
        };
        m.velocity.length() + m.omega.abs() * reach
    }
}

/// The geometry of one primitive.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PrimShape {
    /// Segment `a`-`b`.
    Segment {
        /// First end.
        a: DVec2,
        /// Second end.
        b: DVec2,
    },
    /// Arc, as in [`Shape::Arc`].
    Arc {
        /// Centre.
        center: DVec2,
        /// Radius.
        radius: f64,
        /// Start angle.
        start: f64,
        /// Sweep.
        sweep: f64,
    },
    /// Half-space, as in [`Shape::Plane`].
    Plane {
        /// Point on the plane.
        point: DVec2,
        /// Unit normal.
        normal: DVec2,
    },
}

impl PrimShape {
    /// Closest point of the primitive to `c`.
    #[inline]
    pub fn foot(&self, c: DVec2) -> Foot {
        match *self {
            PrimShape::Segment { a, b } => segment_foot(a, b, c),
            PrimShape::Arc {
                center,
                radius,
                start,
                sweep,
            } => arc_foot(center, radius, start, sweep, c),
            PrimShape::Plane { point, normal } => plane_foot(point, normal, c),
        }
    }

    /// Points along the primitive, for drawing and export: a segment's ends, an arc sampled
    /// finely enough to look round, a plane as a segment reaching `reach` either side of its
    /// point.
    pub fn points(&self, reach: f64) -> Vec<DVec2> {
        match *self {
            PrimShape::Segment { a, b } => vec![a, b],
            PrimShape::Arc {
                center,
                radius,
                start,
                sweep,
            } => {
                let n = ((sweep * 24.0).ceil() as usize).clamp(8, 256);
                (0..=n)
                    .map(|k| {
                        center + DVec2::from_angle(start + sweep * k as f64 / n as f64) * radius
                    })
                    .collect()
            }
            PrimShape::Plane { point, normal } => {
                let t = normal.perp();
                vec![point - t * reach, point + t * reach]
            }
        }
    }

    /// The primitive moved rigidly by `motion` to time `t`.
    pub fn placed(&self, motion: &Motion, t: f64) -> PrimShape {
        match *self {
            PrimShape::Segment { a, b } => PrimShape::Segment {
                a: motion.place(a, t),
                b: motion.place(b, t),
            },
            PrimShape::Arc {
                center,
                radius,
                start,
                sweep,
            } => PrimShape::Arc {
                center: motion.place(center, t),
                radius,
                start: start + motion.angle(t),
                sweep,
            },
            PrimShape::Plane { point, normal } => PrimShape::Plane {
                point: motion.place(point, t),
                normal: DVec2::from_angle(motion.angle(t)).rotate(normal),
            },
        }
    }
}

/// A primitive and its place in its wall.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Primitive {
    /// Index of the wall it belongs to.
    pub wall: u32,
    /// Current geometry.
    pub shape: PrimShape,
    /// Neighbour primitive sharing end `a` (polylines only).
    pub prev: Option<u32>,
    /// Neighbour primitive sharing end `b` (polylines only).
    pub next: Option<u32>,
    /// Absolute turning angle (rad) at the joint with `next`; 0 without one.
    pub bend_next: f64,
}

/// Breaks walls into primitives, in wall order, and returns them with each wall's range.
pub fn compile(walls: &[Wall]) -> (Vec<Primitive>, Vec<std::ops::Range<usize>>) {
    let mut prims = Vec::new();
    let mut ranges = Vec::with_capacity(walls.len());
    for (w, wall) in walls.iter().enumerate() {
        let start = prims.len();
        let single = |shape| Primitive {
            wall: w as u32,
            shape,
            prev: None,
            next: None,
            bend_next: 0.0,
        };
        match &wall.shape {
            Shape::Segment { a, b } => prims.push(single(PrimShape::Segment { a: *a, b: *b })),
            Shape::Arc {
                center,
                radius,
                start,
                sweep,
            } => prims.push(single(PrimShape::Arc {
                center: *center,
                radius: *radius,
                start: *start,
                sweep: *sweep,
            })),
            Shape::Plane { point, normal } => prims.push(single(PrimShape::Plane {
                point: *point,
                normal: normal.normalize(),
            })),
            Shape::Polyline { points, closed } => {
                let n = points.len();
                let m = if *closed { n } else { n - 1 };
                for s in 0..m {
                    let (a, b) = (points[s], points[(s + 1) % n]);
                    let prev = if s > 0 {
                        Some(start + s - 1)
                    } else if *closed {
                        Some(start + m - 1)
                    } else {
                        None
                    };
                    let next = if s + 1 < m {
                        Some(start + s + 1)
                    } else if *closed {
                        Some(start)
                    } else {
                        None
                    };
                    let bend_next = next.map_or(0.0, |_| {
                        let c = points[(s + 2) % n];
                        (b - a).angle_to(c - b).abs()
                    });
                    prims.push(Primitive {
                        wall: w as u32,
                        shape: PrimShape::Segment { a, b },
                        prev: prev.map(|p| p as u32),
                        next: next.map(|p| p as u32),
                        bend_next,
                    });
                }
            }
        }
        ranges.push(start..prims.len());
    }
    (prims, ranges)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    #[test]
    fn closed_polyline_links_round() {
        let square = vec![DVec2::ZERO, DVec2::X, DVec2::ONE, DVec2::Y];
        let w = Wall::fixed(
            Shape::Polyline {
                points: square,
                closed: true,
            },
            0,
        );
        let (p, r) = compile(&[w]);
        assert_eq!(p.len(), 4);
        assert_eq!(r[0], 0..4);
        assert_eq!(p[0].prev, Some(3));
        assert_eq!(p[3].next, Some(0));
        assert!((p[1].bend_next - FRAC_PI_2).abs() < 1e-12);
    }

    #[test]
    fn open_polyline_has_free_ends() {
        let w = Wall::fixed(
            Shape::Polyline {
                points: vec![DVec2::ZERO, DVec2::X, DVec2::new(2.0, 0.0)],
                closed: false,
            },
            0,
        );
        let (p, _) = compile(&[w]);
        assert_eq!((p[0].prev, p[0].next), (None, Some(1)));
        assert_eq!((p[1].prev, p[1].next), (Some(0), None));
        assert_eq!(p[0].bend_next, 0.0);
    }

    #[test]
    fn speed_bound_covers_the_farthest_point() {
        let mut w = Wall::fixed(
            Shape::Segment {
                a: DVec2::ZERO,
                b: DVec2::new(2.0, 0.0),
            },
            0,
        );
        assert_eq!(w.speed_bound(), 0.0);
        w.motion = Some(Motion {
            velocity: DVec2::new(0.0, 3.0),
            omega: -0.5,
            pivot: DVec2::ZERO,
            from: 0.0,
            until: f64::INFINITY,
        });
        // 3 m/s of translation plus 0.5 rad/s at 2 m from the pivot.
        assert_eq!(w.speed_bound(), 4.0);
    }

    #[test]
    fn motion_rotates_about_moving_pivot() {
        let m = Motion {
            velocity: DVec2::new(1.0, 0.0),
            omega: FRAC_PI_2,
            pivot: DVec2::ZERO,
            from: 0.0,
            until: 1.0,
        };
        // After one second: pivot at (1, 0), point (1, 0) rotated a quarter turn to (1, 1).
        let p = m.place(DVec2::X, 1.0);
        assert!((p - DVec2::new(1.0, 1.0)).length() < 1e-12);
        // Beyond `until` nothing moves any more.
        assert_eq!(m.place(DVec2::X, 5.0), p);
        assert_eq!(m.velocity_at(p, 5.0), DVec2::ZERO);
        // Rigid-body velocity: v + omega x (x - pivot).
        let v = m.velocity_at(DVec2::new(1.0, 1.0), 0.5);
        assert!((v - DVec2::new(1.0 - FRAC_PI_2 * 1.0, FRAC_PI_2 * 0.5)).length() < 1e-12);
    }
}
