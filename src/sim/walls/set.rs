//! The walls of a world with their primitives, kept in step: the primitives are those of the
//! walls, placed at the time of the last [`WallSet::place`].

use super::{PrimShape, Primitive, Wall, compile};
use glam::DVec2;
use std::ops::Range;

/// The walls as given, their primitives at the current time, and which of them are present.
#[derive(Clone, Debug, Default)]
pub struct WallSet {
    walls: Vec<Wall>,
    /// Their primitives, at the current time.
    prims: Vec<Primitive>,
    /// The primitives of each wall.
    ranges: Vec<Range<usize>>,
    /// Which primitives exist at the current time.
    active: Vec<bool>,
    /// The primitives in their walls' reference position (at the start of the motion).
    reference: Vec<PrimShape>,
}

/// What placing the walls at a time found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placed {
    /// Bound on the speed of any wall point (m/s).
    pub fastest: f64,
    /// True when a wall appeared or went (the Verlet list is then out of date).
    pub changed: bool,
}

impl WallSet {
    /// The walls, compiled into primitives in their reference position, all present.
    pub fn new(walls: Vec<Wall>) -> Self {
        let (prims, ranges) = compile(&walls);
        Self {
            reference: prims.iter().map(|p| p.shape).collect(),
            active: vec![true; prims.len()],
            walls,
            prims,
            ranges,
        }
    }

    /// The walls as given.
    pub fn walls(&self) -> &[Wall] {
        &self.walls
    }

    /// The primitives, at the current time.
    pub fn prims(&self) -> &[Primitive] {
        &self.prims
    }

    /// The primitives of each wall.
    pub fn ranges(&self) -> &[Range<usize>] {
        &self.ranges
    }

    /// Which primitives exist at the current time.
    pub fn active(&self) -> &[bool] {
        &self.active
    }

    /// The wall that primitive `p` belongs to.
    #[inline]
    pub fn wall_of(&self, p: usize) -> &Wall {
        &self.walls[self.prims[p].wall as usize]
    }

    /// Velocity at `x` of the wall that primitive `p` belongs to, at time `t`.
    #[inline]
    pub fn velocity_at(&self, p: usize, x: DVec2, t: f64) -> DVec2 {
        self.wall_of(p)
            .motion
            .as_ref()
            .map_or(DVec2::ZERO, |m| m.velocity_at(x, t))
    }

    /// Places the walls at time `t`: each moving wall's primitives moved rigidly, each wall
    /// present or not in its time window.
    pub fn place(&mut self, t: f64) -> Placed {
        let mut out = Placed {
            fastest: 0.0,
            changed: false,
        };
        for (w, wall) in self.walls.iter().enumerate() {
            let present = wall.is_present(t);
            for p in self.ranges[w].clone() {
                if self.active[p] != present {
                    self.active[p] = present;
                    out.changed = true;
                }
                let Some(m) = &wall.motion else {
                    continue;
                };
                let shape = self.reference[p].placed(m, t);
                self.prims[p].shape = shape;
                if present && m.is_moving(t) {
                    out.fastest = out.fastest.max(speed_bound(&shape, m, t));
                }
            }
        }
        out
    }
}

/// Bound on the speed of the points of primitive `shape` of a wall moving by `m`, at `t`: the
/// speed at its defining points (an arc's also by its reach from the pivot).
fn speed_bound(shape: &PrimShape, m: &super::Motion, t: f64) -> f64 {
    let pts = match *shape {
        PrimShape::Segment { a, b } => [a, b],
        PrimShape::Arc {
            center,
            radius,
            start,
            ..
        } => [center, center + DVec2::from_angle(start) * radius],
        PrimShape::Plane { point, .. } => [point, point],
    };
    let mut fastest: f64 = 0.0;
    for x in pts {
        fastest = fastest.max(m.velocity_at(x, t).length());
    }
    if let PrimShape::Arc { radius, .. } = *shape {
        fastest = fastest.max(m.velocity.length() + m.omega.abs() * radius);
    }
    fastest
}
