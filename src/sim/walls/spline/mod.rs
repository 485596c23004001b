//! Cubic spline walls.
//!
//! SAND's `SPLINE` routine fits a cubic spline `y = F(x)` through user points
//! (Burden & Faires' natural or clamped tridiagonal algorithm, thesis Figure
//! 4.6) and cuts it into straight segments, short where the curve bends and
//! long where it is flat, so that it can be used as an ordinary polyline wall
//! (`LWall`).
//!
//! This module keeps that exact curve as [`Parametrisation::FunctionOfX`] and
//! adds parametric splines `P(u) = (x(u), y(u))` with chord-length or
//! centripetal knots, so that walls may overhang, loop or close on
//! themselves ([`SplineSpec::closed`], a periodic C2 spline).
//!
//! Each spline piece `i` covers `u ∈ [t_i, t_{i+1}]` and is stored as
//! `P(u) = a_i + b_i s + c_i s² + d_i s³` with the local parameter
//! `s = u - t_i` (the seed's notation: `a` values, `b` slopes, `c` half
//! second derivatives, `d` a sixth of the third derivative).
//!
//! [`CubicSpline::linearise`] turns the curve into polyline vertices under a
//! [`Tolerance`]: either a guaranteed maximum distance between curve and
//! polyline, or SAND's curvature criterion, read as a bound on how far the
//! tangent turns along each segment.

use std::f64::consts::TAU;
use std::fmt;

use glam::DVec2;
use thiserror::Error;

/// Hard cap on the number of segments [`CubicSpline::linearise`] may produce.
///
/// A tolerance far below the curve's size (or below floating-point
/// resolution) would otherwise subdivide for a very long time and exhaust
/// memory; past this many segments linearisation stops with
/// [`SplineError::TooManySegments`] instead.
pub const MAX_SEGMENTS: usize = 1_000_000;

/// Deepest bisection of one spline piece. 2^-64 of a piece is far below f64
/// resolution of the parameter, so reaching it means the criterion cannot be
/// met there (a cusp), not that more work would help.
const MAX_DEPTH: u32 = 64;

/// Condition imposed at one end of an open spline.
///
/// Ignored for closed splines, which are periodic instead.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EndCondition {
    /// Zero second derivative at the end (SAND's "condição de contorno
    /// natural").
    Natural,
    /// Prescribed tangent at the end (SAND's "condição de contorno fixa").
    ///
    /// For parametric splines only the direction of `tangent` matters (it
    /// points along increasing `u`, i.e. from the first towards the last
    /// point): it is normalised and given the length `|P_1 - P_0| / h_0` at
    /// the start and `|P_n - P_{n-1}| / h_{n-1}` at the end, the mean speed
    /// `|dP/du|` of the adjacent piece. With chord-length knots that speed is
    /// 1, so the clamped derivative is the unit tangent and points on a line
    /// clamped along the line stay an exact straight line.
    ///
    /// For [`Parametrisation::FunctionOfX`] the slope `F'` is
    /// `tangent.y / tangent.x` (so the sign of the vector is irrelevant); a
    /// vertical tangent (`tangent.x == 0`) is an error.
    Clamped {
        /// Direction of `dP/du` at this end; must be finite and non-zero.
        tangent: DVec2,
    },
}

/// How the spline parameter `u` is assigned to the control points.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Parametrisation {
    /// Parametric spline, knots at cumulative chord length
    /// `t_{i+1} = t_i + |P_{i+1} - P_i|`, so `u` is close to arc length.
    Chord,
    /// Parametric spline, knots at cumulative square root of chord length
    /// `t_{i+1} = t_i + |P_{i+1} - P_i|^½`. Less prone to overshoot and
    /// self-intersection when point spacing is very uneven.
    Centripetal,
    /// SAND's `y = F(x)`: knots are the `x` of the points, which must be
    /// strictly increasing, and `u` is `x`. Gives exactly the curve of the
    /// seed's tridiagonal algorithm. Cannot be closed.
    FunctionOfX,
}

/// Everything needed to build a [`CubicSpline`].
#[derive(Debug, Clone, PartialEq)]
pub struct SplineSpec {
    /// Control points, in order; the curve passes through every one.
    ///
    /// For a closed curve a last point equal to the first is accepted and
    /// dropped (the closing piece is implied).
    pub points: Vec<DVec2>,
    /// Closed, periodic curve (C2 at the seam too); `start` and `end` are
    /// then ignored.
    pub closed: bool,
    /// Condition at the first point of an open curve.
    pub start: EndCondition,
    /// Condition at the last point of an open curve.
    pub end: EndCondition,
    /// How knots are placed.
    pub parametrisation: Parametrisation,
}

impl SplineSpec {
    /// Open spline with natural ends.
    pub fn open(points: Vec<DVec2>, parametrisation: Parametrisation) -> Self {
        Self {
            points,
            closed: false,
            start: EndCondition::Natural,
            end: EndCondition::Natural,
            parametrisation,
        }
    }

    /// Closed periodic spline (end conditions unused, left `Natural`).
    pub fn closed(points: Vec<DVec2>, parametrisation: Parametrisation) -> Self {
        Self {
            closed: true,
            ..Self::open(points, parametrisation)
        }
    }
}

/// One end of an open curve, used in error messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CurveEnd {
    /// The first control point.
    Start,
    /// The last control point.
    End,
}

impl fmt::Display for CurveEnd {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            CurveEnd::Start => "start",
            CurveEnd::End => "end",
        })
    }
}

/// How finely [`CubicSpline::linearise`] cuts the curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Tolerance {
    /// Largest allowed distance, in the points' length unit, between any
    /// point of the curve and the polyline segment replacing it. Guaranteed
    /// (up to floating-point rounding of the coordinates), not estimated.
    MaxGap(f64),
    /// SAND's curvature criterion (its text asks for `k < 0.25`). The scanned
    /// text does not define the quantity further, so it is read as
    /// dimensionless: the bound, in radians, on the total turning of the
    /// tangent along each segment's sub-arc, `∫ |κ| ds` over the sub-arc
    /// (equivalently: the tangent direction sweeps at most this angle).
    /// For a circle of radius `R` a bound `θ` gives segments of length about
    /// `Rθ` and a gap of about `Rθ²/8`, whatever `R` is.
    Curvature(f64),
}

/// Why a spline could not be built or linearised.
#[derive(Debug, Clone, Copy, PartialEq, Error)]
pub enum SplineError {
    /// Not enough control points (2 for open, 3 distinct for closed curves).
    #[error("a {kind} spline needs at least {needed} points, got {got}")]
    TooFewPoints {
        /// "open" or "closed".
        kind: &'static str,
        /// Minimum number of points.
        needed: usize,
        /// Number of points given (after dropping a closing duplicate).
        got: usize,
    },
    /// A control point has a NaN or infinite coordinate.
    #[error("control point {index} has a non-finite coordinate")]
    NonFinitePoint {
        /// Index of the offending point.
        index: usize,
    },
    /// Two consecutive control points coincide, so the piece between them
    /// has zero length and no parameter interval.
    #[error(
        "control point {index} repeats the point before it \
         (for a closed curve, point 0 follows the last point)"
    )]
    RepeatedPoint {
        /// Index of the second of the two equal points.
        index: usize,
    },
    /// Coordinates so large or close that a knot interval is not a finite,
    /// positive number.
    #[error(
        "the knot interval after control point {index} is not finite and positive (coordinates too large or too close)"
    )]
    DegenerateKnots {
        /// Index of the point starting the bad interval.
        index: usize,
    },
    /// [`Parametrisation::FunctionOfX`] needs strictly increasing `x`.
    #[error("FunctionOfX needs strictly increasing x, but point {index} does not lie right of point {}", .index - 1)]
    NonIncreasingX {
        /// Index of the first point whose `x` is not greater than the
        /// previous one.
        index: usize,
    },
    /// [`Parametrisation::FunctionOfX`] cannot describe a closed curve.
    #[error("FunctionOfX (y = F(x)) cannot be closed")]
    ClosedFunctionOfX,
    /// A clamped end was given a zero tangent, which has no direction.
    #[error("clamped {end} tangent is zero")]
    ZeroTangent {
        /// Which end.
        end: CurveEnd,
    },
    /// A clamped end was given a NaN or infinite tangent.
    #[error("clamped {end} tangent is not finite")]
    NonFiniteTangent {
        /// Which end.
        end: CurveEnd,
    },
    /// A clamped end of a `FunctionOfX` spline has a vertical tangent, i.e.
    /// an infinite slope `F'`.
    #[error("clamped {end} tangent is vertical, an infinite slope for y = F(x)")]
    VerticalTangent {
        /// Which end.
        end: CurveEnd,
    },
    /// A tolerance is zero, negative or NaN.
    #[error("tolerance must be positive, got {value}")]
    InvalidTolerance {
        /// The rejected value.
        value: f64,
    },
    /// Linearisation would need more than [`MAX_SEGMENTS`] segments.
    #[error("linearisation needs more than {limit} segments; use a coarser tolerance")]
    TooManySegments {
        /// The cap that was exceeded.
        limit: usize,
    },
    /// The criterion cannot be met near this parameter however finely the
    /// curve is cut, because bisection reached the resolution of f64 there:
    /// under [`Tolerance::Curvature`] the tangent vanishes (a cusp, which only
    /// contrived parametric data produce); under [`Tolerance::MaxGap`] the
    /// gap asked for is below the rounding of the coordinates.
    #[error(
        "cannot meet the tolerance near parameter {parameter}: it is finer than \
         floating-point resolution there (a cusp, or a gap below rounding)"
    )]
    Unresolvable {
        /// Parameter `u` near which subdivision gave up.
        parameter: f64,
    },
}

/// An interpolating cubic spline `P(u)`, C2 everywhere on its range (and
/// across the seam when closed).
#[derive(Debug, Clone, PartialEq)]
pub struct CubicSpline {
    /// `t_0 < … < t_n`, one per piece boundary (for closed curves `t_n`
    /// belongs to point 0 again).
    knots: Vec<f64>,
    /// Piece widths `h_i`, kept separately because `t_{i+1} - t_i` of
    /// large cumulative knots loses digits for short pieces.
    widths: Vec<f64>,
    /// Control points as used (closing duplicate dropped).
    points: Vec<DVec2>,
    /// `[a, b, c, d]` of each piece, in the local `s = u - t_i`.
    coeffs: Vec<[DVec2; 4]>,
    closed: bool,
    parametrisation: Parametrisation,
}

/// End condition of one scalar coordinate.
#[derive(Debug, Clone, Copy)]
enum ScalarEnd {
    Natural,
    /// First derivative with respect to the knot parameter.
    Clamped(f64),
}

impl CubicSpline {
    /// Builds the spline, checking the input first.
    ///
    /// Errors: fewer than 2 points (3 distinct for closed curves),
    /// non-finite coordinates, equal consecutive points, `FunctionOfX` with
    /// non-increasing `x` or closed, and bad clamped tangents (zero,
    /// non-finite, or vertical in `FunctionOfX`). Clamped tangents are not
    /// checked for closed curves, which ignore them.
    pub fn new(spec: &SplineSpec) -> Result<CubicSpline, SplineError> {
        let points = checked_points(spec)?;
        let (closed, param) = (spec.closed, spec.parametrisation);
        // Point sequence including the closing point for periodic curves, so
        // that piece i always runs from ring[i] to ring[i + 1].
        let mut ring = points.clone();
        if closed {
            ring.push(points[0]);
        }
        let (widths, knots) = knots(&ring, param)?;
        let coeffs = coefficients(spec, &ring, &widths)?;
        Ok(CubicSpline {
            knots,
            widths,
            points,
            coeffs,
            closed,
            parametrisation: param,
        })
    }

    /// Knots `t_0 < t_1 < … < t_n`, `n` = [`piece_count`](Self::piece_count).
    ///
    /// `point(t_i)` is control point `i`; for a closed curve `t_n` closes the
    /// loop back onto point 0. For `FunctionOfX` the knots are the points'
    /// `x`; otherwise `t_0 = 0`.
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }

    /// Control points as used (for closed curves without a repeated closing
    /// point).
    pub fn points(&self) -> &[DVec2] {
        &self.points
    }

    /// Whether the curve is closed (periodic).
    pub fn is_closed(&self) -> bool {
        self.closed
    }

    /// The parametrisation the spline was built with.
    pub fn parametrisation(&self) -> Parametrisation {
        self.parametrisation
    }

    /// Number of cubic pieces: points − 1 for open curves, points for
    /// closed ones.
    pub fn piece_count(&self) -> usize {
        self.coeffs.len()
    }

    /// `[a, b, c, d]` of piece `piece`: on `[t_i, t_{i+1}]`,
    /// `P(u) = a + b s + c s² + d s³` with `s = u - t_i` (the seed's
    /// coefficients; for `FunctionOfX` the `y` components are SAND's
    /// `a_i, b_i, c_i, d_i` and the `x` components are `[x_i, 1, 0, 0]`).
    ///
    /// Panics if `piece >= piece_count()`.
    pub fn coefficients(&self, piece: usize) -> [DVec2; 4] {
        self.coeffs[piece]
    }

    /// Parameter range `(t_0, t_n)`.
    pub fn parameter_range(&self) -> (f64, f64) {
        (self.knots[0], self.knots[self.knots.len() - 1])
    }

    /// Curve point `P(u)`.
    ///
    /// Open curves clamp `u` to the parameter range (a wall does not extend
    /// past its end points); closed curves wrap it periodically. A NaN `u`
    /// gives NaN.
    pub fn point(&self, u: f64) -> DVec2 {
        let (i, s) = self.locate(u);
        eval(&self.coeffs[i], s)
    }

    /// First derivative `dP/du` (same `u` handling as [`point`](Self::point)).
    pub fn first_derivative(&self, u: f64) -> DVec2 {
        let (i, s) = self.locate(u);
        eval_d1(&self.coeffs[i], s)
    }

    /// Second derivative `d²P/du²` (same `u` handling as
    /// [`point`](Self::point)). At a knot the right-hand piece is used; the
    /// spline is C2 so both sides agree to rounding.
    pub fn second_derivative(&self, u: f64) -> DVec2 {
        let (i, s) = self.locate(u);
        eval_d2(&self.coeffs[i], s)
    }

    /// Signed curvature `κ = (P' × P'') / |P'|³`, positive where the curve
    /// turns left (counter-clockwise) as `u` increases. For `FunctionOfX`
    /// this is SAND's `F'' / (1 + F'²)^{3/2}`. NaN where `P' = 0` (a cusp).
    pub fn curvature(&self, u: f64) -> f64 {
        let (i, s) = self.locate(u);
        let d1 = eval_d1(&self.coeffs[i], s);
        let d2 = eval_d2(&self.coeffs[i], s);
        let speed = d1.length();
        if speed == 0.0 {
            return f64::NAN;
        }
        d1.perp_dot(d2) / (speed * speed * speed)
    }

    /// Polyline vertices approximating the curve within `tol`.
    ///
    /// Every control point is a vertex, exactly (so open polylines start and
    /// end at the first and last control points). Each spline piece is
    /// bisected in `u` until every segment meets `tol`, which keeps segments
    /// long where the curve is flat and short where it bends. A closed curve
    /// returns its vertices once each: the first point is *not* repeated at
    /// the end, the closing segment from the last vertex back to the first is
    /// implied.
    ///
    /// A tolerance of `+∞` returns the control polygon. Errors: tolerance
    /// zero, negative or NaN; more than [`MAX_SEGMENTS`] segments; a cusp
    /// under [`Tolerance::Curvature`].
    pub fn linearise(&self, tol: Tolerance) -> Result<Vec<DVec2>, SplineError> {
        Ok(self
            .linearise_impl(tol, MAX_SEGMENTS)?
            .into_iter()
            .map(|(_, p)| p)
            .collect())
    }

    /// Like [`linearise`](Self::linearise) but returns each vertex's
    /// parameter `u` instead of its position (control points at exactly
    /// their knots).
    pub fn linearise_parameters(&self, tol: Tolerance) -> Result<Vec<f64>, SplineError> {
        Ok(self
            .linearise_impl(tol, MAX_SEGMENTS)?
            .into_iter()
            .map(|(u, _)| u)
            .collect())
    }

    fn linearise_impl(
        &self,
        tol: Tolerance,
        limit: usize,
    ) -> Result<Vec<(f64, DVec2)>, SplineError> {
        let value = match tol {
            Tolerance::MaxGap(v) | Tolerance::Curvature(v) => v,
        };
        if value.is_nan() || value <= 0.0 {
            return Err(SplineError::InvalidTolerance { value });
        }
        let n = self.coeffs.len();
        let mut out = Vec::with_capacity(n + 1);
        out.push((self.knots[0], self.points[0]));
        let mut segments = 0usize;
        let mut stack: Vec<(f64, f64, u32)> = Vec::new();
        for i in 0..n {
            let coef = &self.coeffs[i];
            let h = self.widths[i];
            // Depth-first, left half on top, so segments come out in order.
            stack.push((0.0, h, 0));
            while let Some((s0, s1, depth)) = stack.pop() {
                let accept = match tol {
                    Tolerance::MaxGap(g) => gap_within(coef, s0, s1, g),
                    Tolerance::Curvature(theta) => turning(coef, s0, s1) <= theta,
                };
                if accept {
                    segments += 1;
                    if segments > limit {
                        return Err(SplineError::TooManySegments { limit });
                    }
                    if s1 == h {
                        // Piece end: use the control point itself, not the
                        // cubic evaluated at h, so control points are exact.
                        let next = if i + 1 == n && self.closed {
                            self.points[0]
                        } else {
                            self.points[i + 1]
                        };
                        out.push((self.knots[i + 1], next));
                    } else {
                        out.push((self.knots[i] + s1, eval(coef, s1)));
                    }
                } else {
                    let sm = 0.5 * (s0 + s1);
                    if depth >= MAX_DEPTH || !(s0 < sm && sm < s1) {
                        return Err(SplineError::Unresolvable {
                            parameter: self.knots[i] + sm,
                        });
                    }
                    stack.push((sm, s1, depth + 1));
                    stack.push((s0, sm, depth + 1));
                }
            }
        }
        if self.closed {
            // The last vertex is point 0 again; the closing segment is
            // implied rather than repeated.
            out.pop();
        }
        Ok(out)
    }

    /// Piece index and local parameter for `u`.
    fn locate(&self, u: f64) -> (usize, f64) {
        let n = self.coeffs.len();
        let (t0, tn) = self.parameter_range();
        let u = if self.closed {
            let w = t0 + (u - t0).rem_euclid(tn - t0);
            // rem_euclid can round up to the period itself.
            if w >= tn { t0 } else { w }
        } else {
            u.clamp(t0, tn)
        };
        let i = self
            .knots
            .partition_point(|&k| k <= u)
            .saturating_sub(1)
            .min(n - 1);
        (i, u - self.knots[i])
    }
}

/// Slope `F'` of a `FunctionOfX` end condition.
/// The control points of `spec`, checked: finite, enough of them, no two in a row equal, x
/// increasing for a function of x; a closed curve's repeated first point dropped.
fn checked_points(spec: &SplineSpec) -> Result<Vec<DVec2>, SplineError> {
    if let Some(index) = spec.points.iter().position(|p| !p.is_finite()) {
        return Err(SplineError::NonFinitePoint { index });
    }
    let mut points = spec.points.clone();
    let closed = spec.closed;
    let param = spec.parametrisation;
    if closed && param == Parametrisation::FunctionOfX {
        return Err(SplineError::ClosedFunctionOfX);
    }
    // A closed polygon is often written with its first point repeated at
    // the end; the closing piece is implicit here, so drop the copy.
    if closed && points.len() >= 2 && points.first() == points.last() {
        points.pop();
    }
    let needed = if closed { 3 } else { 2 };
    if points.len() < needed {
        return Err(SplineError::TooFewPoints {
            kind: if closed { "closed" } else { "open" },
            needed,
            got: points.len(),
        });
    }
    if let Some(i) = (1..points.len()).find(|&i| points[i] == points[i - 1]) {
        return Err(SplineError::RepeatedPoint { index: i });
    }
    if closed && points[0] == points[points.len() - 1] {
        return Err(SplineError::RepeatedPoint { index: 0 });
    }
    if param == Parametrisation::FunctionOfX
        && let Some(i) = (1..points.len()).find(|&i| points[i].x <= points[i - 1].x)
    {
        return Err(SplineError::NonIncreasingX { index: i });
    }
    Ok(points)
}

/// The widths of the pieces of `ring` (the points, the first repeated at the end of a closed
/// curve) for the parametrisation `param`, and the knots they make.
fn knots(ring: &[DVec2], param: Parametrisation) -> Result<(Vec<f64>, Vec<f64>), SplineError> {
    let pieces = ring.len() - 1;
    let widths: Vec<f64> = (0..pieces)
        .map(|i| {
            let (p, q) = (ring[i], ring[i + 1]);
            match param {
                Parametrisation::FunctionOfX => q.x - p.x,
                // hypot rather than length(): no overflow or underflow of
                // the squares for extreme but representable coordinates.
                Parametrisation::Chord => (q.x - p.x).hypot(q.y - p.y),
                Parametrisation::Centripetal => (q.x - p.x).hypot(q.y - p.y).sqrt(),
            }
        })
        .collect();
    if let Some(index) = widths.iter().position(|h| !(h.is_finite() && *h > 0.0)) {
        return Err(SplineError::DegenerateKnots { index });
    }
    let mut knots = Vec::with_capacity(pieces + 1);
    knots.push(if param == Parametrisation::FunctionOfX {
        ring[0].x
    } else {
        0.0
    });
    for i in 0..pieces {
        // For FunctionOfX the knots are the given x themselves, not sums
        // of differences, so that u = x exactly at every control point.
        let next = if param == Parametrisation::FunctionOfX {
            ring[i + 1].x
        } else {
            knots[i] + widths[i]
        };
        if !next.is_finite() {
            return Err(SplineError::DegenerateKnots { index: i });
        }
        knots.push(next);
    }
    Ok((widths, knots))
}

/// The cubic coefficients of each piece of `ring` over `widths`, with the end conditions of
/// `spec`.
fn coefficients(
    spec: &SplineSpec,
    ring: &[DVec2],
    widths: &[f64],
) -> Result<Vec<[DVec2; 4]>, SplineError> {
    let (closed, param, pieces) = (spec.closed, spec.parametrisation, widths.len());
    let xs: Vec<f64> = ring.iter().map(|p| p.x).collect();
    let ys: Vec<f64> = ring.iter().map(|p| p.y).collect();
    Ok(if closed {
        let cx = periodic_coefficients(widths, &xs);
        let cy = periodic_coefficients(widths, &ys);
        combine(&cx, &cy)
    } else if param == Parametrisation::FunctionOfX {
        let start = function_slope(spec.start, CurveEnd::Start)?;
        let end = function_slope(spec.end, CurveEnd::End)?;
        let cy = open_coefficients(widths, &ys, start, end);
        // x(u) = u exactly: the identity written as a cubic, rather than
        // a second spline solve that would only reproduce it to rounding.
        let cx: Vec<[f64; 4]> = xs[..pieces].iter().map(|&x| [x, 1.0, 0.0, 0.0]).collect();
        combine(&cx, &cy)
    } else {
        let n = pieces;
        // Same hypot as the chord widths, so the speed is exactly 1 for
        // chord knots.
        let dist = |p: DVec2, q: DVec2| (q.x - p.x).hypot(q.y - p.y);
        let start_speed = dist(ring[0], ring[1]) / widths[0];
        let end_speed = dist(ring[n - 1], ring[n]) / widths[n - 1];
        let start = parametric_tangent(spec.start, CurveEnd::Start, start_speed)?;
        let end = parametric_tangent(spec.end, CurveEnd::End, end_speed)?;
        let cx = open_coefficients(
            widths,
            &xs,
            start.map_or(ScalarEnd::Natural, |t| ScalarEnd::Clamped(t.x)),
            end.map_or(ScalarEnd::Natural, |t| ScalarEnd::Clamped(t.x)),
        );
        let cy = open_coefficients(
            widths,
            &ys,
            start.map_or(ScalarEnd::Natural, |t| ScalarEnd::Clamped(t.y)),
            end.map_or(ScalarEnd::Natural, |t| ScalarEnd::Clamped(t.y)),
        );
        combine(&cx, &cy)
    })
}

fn function_slope(end: EndCondition, which: CurveEnd) -> Result<ScalarEnd, SplineError> {
    match end {
        EndCondition::Natural => Ok(ScalarEnd::Natural),
        EndCondition::Clamped { tangent } => {
            check_tangent(tangent, which)?;
            let slope = tangent.y / tangent.x;
            if !slope.is_finite() {
                return Err(SplineError::VerticalTangent { end: which });
            }
            Ok(ScalarEnd::Clamped(slope))
        }
    }
}

/// `dP/du` of a parametric clamped end: the direction given, the length
/// `speed` (see [`EndCondition::Clamped`]).
fn parametric_tangent(
    end: EndCondition,
    which: CurveEnd,
    speed: f64,
) -> Result<Option<DVec2>, SplineError> {
    match end {
        EndCondition::Natural => Ok(None),
        EndCondition::Clamped { tangent } => {
            check_tangent(tangent, which)?;
            // Divide by the largest component first so that normalising a
            // tiny (or huge) but valid vector cannot underflow (overflow).
            let m = tangent.x.abs().max(tangent.y.abs());
            let unit = (tangent / m).normalize();
            Ok(Some(unit * speed))
        }
    }
}

fn check_tangent(tangent: DVec2, which: CurveEnd) -> Result<(), SplineError> {
    if !tangent.is_finite() {
        return Err(SplineError::NonFiniteTangent { end: which });
    }
    if tangent == DVec2::ZERO {
        return Err(SplineError::ZeroTangent { end: which });
    }
    Ok(())
}

/// Seed algorithm (thesis Fig. 4.6, Burden & Faires) for one coordinate:
/// values `a_0..a_n` at knots with widths `h`, returns `[a, b, c, d]` per
/// piece.
fn open_coefficients(h: &[f64], a: &[f64], start: ScalarEnd, end: ScalarEnd) -> Vec<[f64; 4]> {
    let n = h.len();
    let mut l = vec![0.0; n + 1];
    let mut mu = vec![0.0; n + 1];
    let mut z = vec![0.0; n + 1];
    match start {
        ScalarEnd::Natural => {
            l[0] = 1.0;
            mu[0] = 0.0;
            z[0] = 0.0;
        }
        ScalarEnd::Clamped(fpo) => {
            let alpha0 = 3.0 * (a[1] - a[0]) / h[0] - 3.0 * fpo;
            l[0] = 2.0 * h[0];
            mu[0] = 0.5;
            z[0] = alpha0 / l[0];
        }
    }
    for i in 1..n {
        let alpha = 3.0 / h[i] * (a[i + 1] - a[i]) - 3.0 / h[i - 1] * (a[i] - a[i - 1]);
        // The seed writes 2 (x_{i+1} - x_{i-1}); h_{i-1} + h_i is the same
        // number without cancellation between large knots.
        l[i] = 2.0 * (h[i - 1] + h[i]) - h[i - 1] * mu[i - 1];
        mu[i] = h[i] / l[i];
        z[i] = (alpha - h[i - 1] * z[i - 1]) / l[i];
    }
    let mut c = vec![0.0; n + 1];
    match end {
        // l_n = 1, z_n = 0, c_n = 0.
        ScalarEnd::Natural => c[n] = 0.0,
        ScalarEnd::Clamped(fpn) => {
            let alpha_n = 3.0 * fpn - 3.0 * (a[n] - a[n - 1]) / h[n - 1];
            let l_n = h[n - 1] * (2.0 - mu[n - 1]);
            c[n] = (alpha_n - h[n - 1] * z[n - 1]) / l_n;
        }
    }
    for j in (0..n).rev() {
        c[j] = z[j] - mu[j] * c[j + 1];
    }
    finish_coefficients(h, a, &c)
}

/// Periodic spline of one coordinate: `a` has `m + 1` values with
/// `a_m = a_0`, `h` has `m` widths. Solves the cyclic tridiagonal system
///
/// `h_{i-1} c_{i-1} + 2 (h_{i-1} + h_i) c_i + h_i c_{i+1}
///   = 3 (a_{i+1} - a_i) / h_i - 3 (a_i - a_{i-1}) / h_{i-1}`
///
/// (indices mod `m`), i.e. the seed's interior equations applied at every
/// knot, by Sherman–Morrison: the corner entries are moved into a rank-one
/// correction so that two ordinary tridiagonal (Thomas) solves suffice. The
/// matrix is strictly diagonally dominant, so no pivoting is needed.
fn periodic_coefficients(h: &[f64], a: &[f64]) -> Vec<[f64; 4]> {
    let m = h.len();
    debug_assert!(m >= 3 && a.len() == m + 1);
    let prev = |i: usize| (i + m - 1) % m;
    let mut sub = vec![0.0; m];
    let mut diag = vec![0.0; m];
    let mut sup = vec![0.0; m];
    let mut rhs = vec![0.0; m];
    for i in 0..m {
        let hp = h[prev(i)];
        let ap = a[prev(i)];
        sub[i] = hp;
        diag[i] = 2.0 * (hp + h[i]);
        sup[i] = h[i];
        rhs[i] = 3.0 / h[i] * (a[i + 1] - a[i]) - 3.0 / hp * (a[i] - ap);
    }
    // Corners: row 0 couples to c_{m-1}, row m-1 to c_0.
    let beta = sub[0];
    let alpha = sup[m - 1];
    let gamma = -diag[0];
    diag[0] -= gamma;
    diag[m - 1] -= alpha * beta / gamma;
    let y = thomas(&sub, &diag, &sup, &rhs);
    let mut u = vec![0.0; m];
    u[0] = gamma;
    u[m - 1] = alpha;
    let q = thomas(&sub, &diag, &sup, &u);
    let factor = (y[0] + beta * y[m - 1] / gamma) / (1.0 + q[0] + beta * q[m - 1] / gamma);
    let mut c: Vec<f64> = y.iter().zip(&q).map(|(y, q)| y - factor * q).collect();
    c.push(c[0]);
    finish_coefficients(h, a, &c)
}

/// Tridiagonal solve; `sub[0]` and `sup[last]` are not used.
fn thomas(sub: &[f64], diag: &[f64], sup: &[f64], rhs: &[f64]) -> Vec<f64> {
    let m = diag.len();
    let mut cp = vec![0.0; m];
    let mut dp = vec![0.0; m];
    cp[0] = sup[0] / diag[0];
    dp[0] = rhs[0] / diag[0];
    for i in 1..m {
        let den = diag[i] - sub[i] * cp[i - 1];
        cp[i] = sup[i] / den;
        dp[i] = (rhs[i] - sub[i] * dp[i - 1]) / den;
    }
    let mut x = dp;
    for i in (0..m - 1).rev() {
        x[i] -= cp[i] * x[i + 1];
    }
    x
}

/// Seed's back-substitution formulas for `b` and `d` from `c`.
fn finish_coefficients(h: &[f64], a: &[f64], c: &[f64]) -> Vec<[f64; 4]> {
    (0..h.len())
        .map(|j| {
            let b = (a[j + 1] - a[j]) / h[j] - h[j] * (c[j + 1] + 2.0 * c[j]) / 3.0;
            let d = (c[j + 1] - c[j]) / (3.0 * h[j]);
            [a[j], b, c[j], d]
        })
        .collect()
}

fn combine(cx: &[[f64; 4]], cy: &[[f64; 4]]) -> Vec<[DVec2; 4]> {
    cx.iter()
        .zip(cy)
        .map(|(x, y)| std::array::from_fn(|k| DVec2::new(x[k], y[k])))
        .collect()
}

fn eval(c: &[DVec2; 4], s: f64) -> DVec2 {
    c[0] + s * (c[1] + s * (c[2] + s * c[3]))
}

fn eval_d1(c: &[DVec2; 4], s: f64) -> DVec2 {
    c[1] + s * (2.0 * c[2] + s * (3.0 * c[3]))
}

fn eval_d2(c: &[DVec2; 4], s: f64) -> DVec2 {
    2.0 * c[2] + 6.0 * s * c[3]
}

/// Real roots of `q2 s² + q1 s + q0` (NaN where absent), plus the vertex
/// `-q1 / 2 q2`: a double root that rounding pushed to a slightly negative
/// discriminant is still found that way. Callers only use these as extra
/// candidate points, so a spurious one costs nothing.
fn quadratic_roots(q2: f64, q1: f64, q0: f64) -> [f64; 3] {
    let mut r = [f64::NAN; 3];
    if q2 != 0.0 {
        r[0] = -q1 / (2.0 * q2);
        let disc = q1 * q1 - 4.0 * q2 * q0;
        if disc >= 0.0 {
            // Numerically stable pair: no cancellation in q.
            let q = -0.5 * (q1 + disc.sqrt().copysign(q1));
            if q != 0.0 {
                r[1] = q / q2;
                r[2] = q0 / q;
            } else {
                r[1] = 0.0;
            }
        }
    } else if q1 != 0.0 {
        r[0] = -q0 / q1;
    }
    r
}

/// Whether the sub-arc `s ∈ [s0, s1]` of one piece stays within `g` of its
/// chord segment.
///
/// First the cheap rigorous bound: with `E(s) = P(s) - L(s)` (L the chord's
/// linear interpolant) `|E(s)| ≤ (s - s0)(s1 - s)/2 · max|P''| ≤
/// (Δs²/8) max|P''|`, and `P''` is linear on a piece so its largest norm is
/// at an end. Because that bound ignores the direction of `P''` it is loose
/// wherever `P''` runs along the chord (uneven parametric speed), so when it
/// fails the distance is bounded sharply instead: the curve's offsets
/// across and along the chord are cubics in `s`, whose extremes lie at the
/// ends or at roots of their quadratic derivatives. The distance to the
/// segment is at most `hypot(max |across|, max overshoot past either end)`,
/// exact when there is no overshoot.
fn gap_within(coef: &[DVec2; 4], s0: f64, s1: f64, g: f64) -> bool {
    let ds = s1 - s0;
    let m2 = eval_d2(coef, s0).length().max(eval_d2(coef, s1).length());
    if ds * ds / 8.0 * m2 <= g {
        return true;
    }
    sharp_gap(coef, s0, s1) <= g
}

/// Upper bound (sharp, see [`gap_within`]) on the distance from the sub-arc
/// to its chord segment; infinite when the chord has no direction.
fn sharp_gap(coef: &[DVec2; 4], s0: f64, s1: f64) -> f64 {
    let p0 = eval(coef, s0);
    let chord = eval(coef, s1) - p0;
    let len = chord.x.hypot(chord.y);
    if !(len > 0.0 && len.is_finite()) {
        return f64::INFINITY;
    }
    let along = chord / len;
    let across = along.perp();
    // Work with Q(s) = P(s) - p0 so no large constant swamps the gap.
    let q = [coef[0] - p0, coef[1], coef[2], coef[3]];
    let proj = |v: DVec2| [v.dot(q[0]), v.dot(q[1]), v.dot(q[2]), v.dot(q[3])];
    let k_across = proj(across);
    let k_along = proj(along);
    let horner = |k: &[f64; 4], s: f64| k[0] + s * (k[1] + s * (k[2] + s * k[3]));
    let r1 = quadratic_roots(3.0 * k_across[3], 2.0 * k_across[2], k_across[1]);
    let r2 = quadratic_roots(3.0 * k_along[3], 2.0 * k_along[2], k_along[1]);
    let mut max_across: f64 = 0.0;
    let mut max_over: f64 = 0.0;
    let candidates = [s0, s1, 0.5 * (s0 + s1)].into_iter().chain(r1).chain(r2);
    for s in candidates.filter(|s| *s >= s0 && *s <= s1) {
        max_across = max_across.max(horner(&k_across, s).abs());
        let t = horner(&k_along, s);
        max_over = max_over.max(-t).max(t - len);
    }
    max_across.hypot(max_over)
}

/// Total absolute turning `∫ |κ| ds` of the tangent over `s ∈ [s0, s1]`,
/// in radians, computed exactly (to rounding).
///
/// `P' × P''` is only quadratic for a cubic (`2 b×c + 6 b×d s + 6 c×d s²`,
/// the cubic terms cancel), so its roots split the interval into runs where
/// the tangent turns one way only; over such a run the turning is the angle
/// between the end tangents, unfolded by [`run_turning`] (the hodograph
/// `P'` of a cubic is a parabola, so no run sweeps 2π or more).
///
/// Infinite where the tangent vanishes (a cusp: no direction to turn).
fn turning(coef: &[DVec2; 4], s0: f64, s1: f64) -> f64 {
    let [_, b, c, d] = *coef;
    let x2 = 6.0 * c.perp_dot(d);
    let x1 = 6.0 * b.perp_dot(d);
    let x0 = 2.0 * b.perp_dot(c);
    let cross = |s: f64| x0 + s * (x1 + s * x2);
    let mut cuts = [s0, f64::NAN, f64::NAN, f64::NAN, s1];
    for (slot, r) in cuts[1..4].iter_mut().zip(quadratic_roots(x2, x1, x0)) {
        if r > s0 && r < s1 {
            *slot = r;
        }
    }
    let mut cuts: Vec<f64> = cuts.into_iter().filter(|s| !s.is_nan()).collect();
    cuts.sort_by(f64::total_cmp);
    let speed_ref = cuts
        .iter()
        .map(|&s| eval_d1(coef, s).length())
        .fold(0.0, f64::max);
    let mut total = 0.0;
    for w in cuts.windows(2) {
        let (p, q) = (w[0], w[1]);
        let tp = eval_d1(coef, p);
        let tq = eval_d1(coef, q);
        // Relative threshold: a tangent this small against the rest of the
        // sub-arc has no meaningful direction.
        if !(tp.length() > 1e-12 * speed_ref && tq.length() > 1e-12 * speed_ref) {
            return f64::INFINITY;
        }
        total += run_turning(tp, tq, cross(0.5 * (p + q)));
    }
    total
}

/// Turning from tangent `tp` to `tq` along a run where the tangent turns
/// only one way, the sign of `P' × P''` being that of `expected`.
///
/// `atan2` folds the angle into `(-π, π]`; a run sweeps less than 2π, so a
/// result of the wrong sign means the tangent went the long way round.
/// (The caller also cuts at the vertex of `P' × P''`, which in practice
/// keeps runs under π, so this is a safety net.)
fn run_turning(tp: DVec2, tq: DVec2, expected: f64) -> f64 {
    let mut delta = tp.perp_dot(tq).atan2(tp.dot(tq));
    // Only a clear disagreement is a fold; tiny angles of either sign are
    // rounding on a (nearly) straight run.
    if delta * expected < 0.0 && delta.abs() > 1e-9 {
        delta += TAU.copysign(expected);
    }
    delta.abs()
}

#[cfg(test)]
mod tests;
