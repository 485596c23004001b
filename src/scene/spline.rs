//! Spline walls of the scene: control points to the polyline the core sees.
//!
//! The control points are what is saved and edited; the segments are derived here, each time
//! a scene is built, with the tolerance the user gave: the largest gap between the curve and
//! its segments (default [`DEFAULT_GAP_FRACTION`] of the control points' extent), or SAND's
//! bound on how far the tangent may turn along one segment.

use super::{ParametrisationSpec, SceneError, SplineEndSpec, SplineWallSpec};
use crate::sim::walls::spline::{
    CubicSpline, EndCondition, Parametrisation, SplineSpec, Tolerance,
};
use glam::DVec2;

/// Default largest gap, as a fraction of the diagonal of the control points' bounding box.
pub const DEFAULT_GAP_FRACTION: f64 = 1e-3;

fn end(
    at: &str,
    field: &str,
    condition: Option<SplineEndSpec>,
    tangent: Option<DVec2>,
) -> Result<EndCondition, SceneError> {
    match (condition.unwrap_or_default(), tangent) {
        (SplineEndSpec::Natural, None) => Ok(EndCondition::Natural),
        (SplineEndSpec::Natural, Some(_)) => Err(SceneError::invalid(
            format!("{at}.{field}_tangent"),
            format!("is given but {field}_condition is natural: set it to \"clamped\""),
        )),
        (SplineEndSpec::Clamped, Some(tangent)) => Ok(EndCondition::Clamped { tangent }),
        (SplineEndSpec::Clamped, None) => Err(SceneError::invalid(
            format!("{at}.{field}_tangent"),
            format!("missing: a clamped {field} needs its tangent"),
        )),
    }
}

/// The spline of a spline wall, checked.
pub fn curve(at: &str, w: &SplineWallSpec) -> Result<CubicSpline, SceneError> {
    let spec = SplineSpec {
        points: w.points.clone(),
        closed: w.closed.unwrap_or(false),
        start: end(at, "start", w.start_condition, w.start_tangent)?,
        end: end(at, "end", w.end_condition, w.end_tangent)?,
        parametrisation: match w.parametrisation.unwrap_or_default() {
            ParametrisationSpec::Chord => Parametrisation::Chord,
            ParametrisationSpec::Centripetal => Parametrisation::Centripetal,
            ParametrisationSpec::FunctionOfX => Parametrisation::FunctionOfX,
        },
    };
    CubicSpline::new(&spec).map_err(|e| SceneError::invalid(format!("{at}.points"), e.to_string()))
}

/// The tolerance of a spline wall.
pub fn tolerance(at: &str, w: &SplineWallSpec) -> Result<Tolerance, SceneError> {
    match (w.tolerance, w.curvature) {
        (Some(_), Some(_)) => Err(SceneError::invalid(
            format!("{at}.curvature"),
            "give either tolerance (a gap) or curvature (a turning angle), not both",
        )),
        (Some(g), None) => Ok(Tolerance::MaxGap(g)),
        (None, Some(k)) => Ok(Tolerance::Curvature(k)),
        (None, None) => {
            let pts = &w.points;
            let (lo, hi) = pts.iter().fold(
                (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
                |(lo, hi), p| (lo.min(*p), hi.max(*p)),
            );
            Ok(Tolerance::MaxGap(DEFAULT_GAP_FRACTION * (hi - lo).length()))
        }
    }
}

/// The polyline vertices of a spline wall (a closed spline does not repeat its first point).
pub fn polyline(at: &str, w: &SplineWallSpec) -> Result<Vec<DVec2>, SceneError> {
    let field = if w.curvature.is_some() {
        "curvature"
    } else {
        "tolerance"
    };
    let tol = tolerance(at, w)?;
    curve(at, w)?
        .linearise(tol)
        .map_err(|e| SceneError::invalid(format!("{at}.{field}"), e.to_string()))
}

/// Number of straight segments a spline wall becomes.
pub fn segment_count(at: &str, w: &SplineWallSpec) -> Result<usize, SceneError> {
    let n = polyline(at, w)?.len();
    Ok(if w.closed.unwrap_or(false) { n } else { n - 1 })
}
