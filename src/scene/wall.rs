//! A wall of the scene, typed: what every wall has ([`WallSpec`]) and the geometry of its type
//! ([`WallShape`], one variant per `type`), so that a wall without its fields, or with the
//! fields of another type, cannot be made once the file is read.
//!
//! In the file a wall is one flat object with its `type` beside its fields (see
//! `docs/scene-format.md`). It is read through that flat form ([`WallFields`]) and then typed,
//! rather than by serde's internally tagged enum: a tagged enum buffers the object before it
//! reads it, so that a wrong value (`"radius": "x"`) would lose its line, column and field. The
//! flat form keeps them; the typing names the field that is missing or does not belong
//! (`walls[3].radius`). Written back, the flat form gives the same bytes as before.

use super::{MotionSpec, ParametrisationSpec, SplineEndSpec, WallKind};
use glam::DVec2;
use serde::de::value::MapAccessDeserializer;
use serde::de::{self, MapAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize};

/// One wall.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(into = "WallFields")]
pub struct WallSpec {
    /// Material name.
    pub material: String,
    /// A name for the user (probes refer to walls by index or name).
    pub name: Option<String>,
    /// The geometry, by type.
    pub shape: WallShape,
    /// The wall exists from this time (s).
    pub from: Option<f64>,
    /// The wall exists until this time (s): a gate removed then.
    pub until: Option<f64>,
    /// Prescribed motion.
    pub motion: Option<MotionSpec>,
}

/// The geometry of a wall, one variant per wall type. An optional field stays an `Option` so
/// that a file that writes its default (`"closed": false`) is written back as it was.
#[derive(Clone, Debug, PartialEq)]
pub enum WallShape {
    /// A segment `a`-`b`.
    Segment {
        /// First end.
        a: DVec2,
        /// Second end.
        b: DVec2,
    },
    /// A polyline through `points`.
    Polyline {
        /// Vertices.
        points: Vec<DVec2>,
        /// Closed into a polygon (default open).
        closed: Option<bool>,
    },
    /// An arc of a circle, counter-clockwise from `start`.
    Arc {
        /// Centre.
        center: DVec2,
        /// Radius.
        radius: f64,
        /// Start angle (rad).
        start: f64,
        /// Angular extent (rad), in (0, 2 pi].
        sweep: f64,
    },
    /// A half-space.
    Plane {
        /// A point on it.
        point: DVec2,
        /// Normal towards the free side.
        normal: DVec2,
    },
    /// A cubic spline through control points, linearised into a polyline.
    Spline(SplineWallSpec),
}

/// A spline wall's control points and options.
#[derive(Clone, Debug, PartialEq)]
pub struct SplineWallSpec {
    /// Control points.
    pub points: Vec<DVec2>,
    /// A periodic spline (default open).
    pub closed: Option<bool>,
    /// Condition at the first point (open splines; default natural).
    pub start_condition: Option<SplineEndSpec>,
    /// Condition at the last point (open splines; default natural).
    pub end_condition: Option<SplineEndSpec>,
    /// Tangent at the first point, for a clamped start.
    pub start_tangent: Option<DVec2>,
    /// Tangent at the last point, for a clamped end.
    pub end_tangent: Option<DVec2>,
    /// Parametrisation (default chord length).
    pub parametrisation: Option<ParametrisationSpec>,
    /// Largest gap between the curve and its segments (m).
    pub tolerance: Option<f64>,
    /// Largest turning of the tangent along one segment (rad), SAND's curvature bound; instead
    /// of `tolerance`.
    pub curvature: Option<f64>,
}

impl SplineWallSpec {
    /// An open spline through `points`, every option at its default.
    pub fn through(points: Vec<DVec2>) -> Self {
        Self {
            points,
            closed: None,
            start_condition: None,
            end_condition: None,
            start_tangent: None,
            end_tangent: None,
            parametrisation: None,
            tolerance: None,
            curvature: None,
        }
    }
}

impl WallShape {
    /// The wall type of this shape.
    pub fn kind(&self) -> WallKind {
        match self {
            Self::Segment { .. } => WallKind::Segment,
            Self::Polyline { .. } => WallKind::Polyline,
            Self::Arc { .. } => WallKind::Arc,
            Self::Plane { .. } => WallKind::Plane,
            Self::Spline(_) => WallKind::Spline,
        }
    }

    /// The vertices of a polyline or the control points of a spline; `None` for the others.
    pub fn points(&self) -> Option<&Vec<DVec2>> {
        match self {
            Self::Polyline { points, .. } | Self::Spline(SplineWallSpec { points, .. }) => {
                Some(points)
            }
            _ => None,
        }
    }

    /// [`Self::points`], to edit.
    pub fn points_mut(&mut self) -> Option<&mut Vec<DVec2>> {
        match self {
            Self::Polyline { points, .. } | Self::Spline(SplineWallSpec { points, .. }) => {
                Some(points)
            }
            _ => None,
        }
    }

    /// A closed polyline or a periodic spline.
    pub fn closed(&self) -> bool {
        match self {
            Self::Polyline { closed, .. } | Self::Spline(SplineWallSpec { closed, .. }) => {
                closed.unwrap_or(false)
            }
            _ => false,
        }
    }

    /// The `closed` flag of a polyline or a spline, to edit; `None` for the others.
    pub fn closed_mut(&mut self) -> Option<&mut Option<bool>> {
        match self {
            Self::Polyline { closed, .. } | Self::Spline(SplineWallSpec { closed, .. }) => {
                Some(closed)
            }
            _ => None,
        }
    }

    /// Every point that places the shape (ends, vertices, control points, the arc's centre,
    /// the plane's point), to move them together.
    pub fn anchors_mut(&mut self) -> Vec<&mut DVec2> {
        match self {
            Self::Segment { a, b } => vec![a, b],
            Self::Polyline { points, .. } | Self::Spline(SplineWallSpec { points, .. }) => {
                points.iter_mut().collect()
            }
            Self::Arc { center, .. } => vec![center],
            Self::Plane { point, .. } => vec![point],
        }
    }
}

impl WallSpec {
    /// A wall of `shape` and `material`, present all the time, unnamed, at rest.
    pub fn new(shape: WallShape, material: &str) -> Self {
        Self {
            material: material.to_string(),
            name: None,
            shape,
            from: None,
            until: None,
            motion: None,
        }
    }

    /// The wall type.
    pub fn kind(&self) -> WallKind {
        self.shape.kind()
    }
}

/// Reads the flat form in the wall's own object, then types it: an error of the typing is then
/// placed at the end of that object (`walls[3]`), not at the end of the list.
impl<'de> Deserialize<'de> for WallSpec {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Typed;
        impl<'de> Visitor<'de> for Typed {
            type Value = WallSpec;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a wall object")
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<WallSpec, A::Error> {
                let fields = WallFields::deserialize(MapAccessDeserializer::new(map))?;
                WallSpec::try_from(fields).map_err(de::Error::custom)
            }
        }
        d.deserialize_map(Typed)
    }
}

/// A wall as the file writes it: one flat object, the fields of its `type` present and the
/// others absent. The field order is the order written.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallFields {
    #[serde(rename = "type")]
    kind: WallKind,
    material: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    name: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    a: Option<DVec2>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    b: Option<DVec2>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    points: Option<Vec<DVec2>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    closed: Option<bool>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    start_condition: Option<SplineEndSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    end_condition: Option<SplineEndSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    start_tangent: Option<DVec2>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    end_tangent: Option<DVec2>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    parametrisation: Option<ParametrisationSpec>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    tolerance: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    curvature: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    center: Option<DVec2>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    radius: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    start: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    sweep: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    point: Option<DVec2>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    normal: Option<DVec2>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    from: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    until: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    motion: Option<MotionSpec>,
}

/// The element of an error found in typing a wall, which the parser places at the end of the
/// wall's object (`walls[3]`): the field the message names (`walls[3].radius`).
pub(super) fn field_path(at: String, message: &str) -> String {
    let Some(rest) = ["missing field `", "field `"]
        .iter()
        .find_map(|p| message.strip_prefix(p))
    else {
        return at;
    };
    let field = rest.split('`').next().unwrap_or_default();
    // Only a wall's own element: `walls[3]`, not a deeper one nor another list.
    match at.strip_prefix("walls[") {
        Some(tail) if tail.ends_with(']') && !tail.contains('.') => format!("{at}.{field}"),
        _ => at,
    }
}

/// The fields each type of wall takes, beyond the common ones.
fn fields_of(kind: WallKind) -> &'static [&'static str] {
    match kind {
        WallKind::Segment => &["a", "b"],
        WallKind::Polyline => &["points", "closed"],
        WallKind::Arc => &["center", "radius", "start", "sweep"],
        WallKind::Plane => &["point", "normal"],
        WallKind::Spline => &[
            "points",
            "closed",
            "start_condition",
            "end_condition",
            "start_tangent",
            "end_tangent",
            "parametrisation",
            "tolerance",
            "curvature",
        ],
    }
}

fn required<T>(field: &str, v: Option<T>) -> Result<T, String> {
    v.ok_or_else(|| format!("missing field `{field}`"))
}

impl TryFrom<WallFields> for WallSpec {
    type Error = String;

    fn try_from(f: WallFields) -> Result<Self, String> {
        let given = [
            ("a", f.a.is_some()),
            ("b", f.b.is_some()),
            ("points", f.points.is_some()),
            ("closed", f.closed.is_some()),
            ("center", f.center.is_some()),
            ("radius", f.radius.is_some()),
            ("start", f.start.is_some()),
            ("sweep", f.sweep.is_some()),
            ("point", f.point.is_some()),
            ("normal", f.normal.is_some()),
            ("start_condition", f.start_condition.is_some()),
            ("end_condition", f.end_condition.is_some()),
            ("start_tangent", f.start_tangent.is_some()),
            ("end_tangent", f.end_tangent.is_some()),
            ("parametrisation", f.parametrisation.is_some()),
            ("tolerance", f.tolerance.is_some()),
            ("curvature", f.curvature.is_some()),
        ];
        let allowed = fields_of(f.kind);
        if let Some((field, _)) = given
            .iter()
            .find(|(field, present)| *present && !allowed.contains(field))
        {
            return Err(format!(
                "field `{field}` does not belong to a wall of type {} (its fields: {})",
                format!("{:?}", f.kind).to_lowercase(),
                allowed.join(", ")
            ));
        }
        let shape = match f.kind {
            WallKind::Segment => WallShape::Segment {
                a: required("a", f.a)?,
                b: required("b", f.b)?,
            },
            WallKind::Polyline => WallShape::Polyline {
                points: required("points", f.points)?,
                closed: f.closed,
            },
            WallKind::Arc => WallShape::Arc {
                center: required("center", f.center)?,
                radius: required("radius", f.radius)?,
                start: required("start", f.start)?,
                sweep: required("sweep", f.sweep)?,
            },
            WallKind::Plane => WallShape::Plane {
                point: required("point", f.point)?,
                normal: required("normal", f.normal)?,
            },
            WallKind::Spline => WallShape::Spline(SplineWallSpec {
                points: required("points", f.points)?,
                closed: f.closed,
                start_condition: f.start_condition,
                end_condition: f.end_condition,
                start_tangent: f.start_tangent,
                end_tangent: f.end_tangent,
                parametrisation: f.parametrisation,
                tolerance: f.tolerance,
                curvature: f.curvature,
            }),
        };
        Ok(WallSpec {
            material: f.material,
            name: f.name,
            shape,
            from: f.from,
            until: f.until,
            motion: f.motion,
        })
    }
}

impl From<WallSpec> for WallFields {
    fn from(w: WallSpec) -> Self {
        let mut f = WallFields {
            kind: w.shape.kind(),
            material: w.material,
            name: w.name,
            a: None,
            b: None,
            points: None,
            closed: None,
            start_condition: None,
            end_condition: None,
            start_tangent: None,
            end_tangent: None,
            parametrisation: None,
            tolerance: None,
            curvature: None,
            center: None,
            radius: None,
            start: None,
            sweep: None,
            point: None,
            normal: None,
            from: w.from,
            until: w.until,
            motion: w.motion,
        };
        match w.shape {
            WallShape::Segment { a, b } => (f.a, f.b) = (Some(a), Some(b)),
            WallShape::Polyline { points, closed } => (f.points, f.closed) = (Some(points), closed),
            WallShape::Arc {
                center,
                radius,
                start,
                sweep,
            } => {
                f.center = Some(center);
                f.radius = Some(radius);
                f.start = Some(start);
                f.sweep = Some(sweep);
            }
            WallShape::Plane { point, normal } => (f.point, f.normal) = (Some(point), Some(normal)),
            WallShape::Spline(s) => {
                f.points = Some(s.points);
                f.closed = s.closed;
                f.start_condition = s.start_condition;
                f.end_condition = s.end_condition;
                f.start_tangent = s.start_tangent;
                f.end_tangent = s.end_tangent;
                f.parametrisation = s.parametrisation;
                f.tolerance = s.tolerance;
                f.curvature = s.curvature;
            }
        }
        f
    }
}

#[cfg(test)]
mod tests {
    use crate::scene::{Scene, SceneError};

    fn scene_with(wall: &str) -> String {
        format!(
            "{{\"version\": 1, \"materials\": {{}},\n \"walls\": [\n  {{\"type\": \"plane\", \
             \"point\": [0.0, 0.0], \"normal\": [0.0, 1.0], \"material\": \"m\"}},\n  {wall}\n ]}}"
        )
    }

    fn parse_error(wall: &str) -> (usize, String, String) {
        match Scene::from_json(&scene_with(wall)) {
            Err(SceneError::Parse {
                line, at, message, ..
            }) => (line, at, message),
            other => panic!("{wall}: {other:?}"),
        }
    }

    #[test]
    fn a_typing_error_names_the_wall_and_its_field() {
        let (_, at, m) = parse_error(r#"{"type": "segment", "a": [0, 0], "material": "m"}"#);
        assert_eq!(
            (at.as_str(), m.as_str()),
            ("walls[1].b", "missing field `b`")
        );
        let (_, at, m) = parse_error(
            r#"{"a": [0, 0], "b": [1, 0], "radius": 2, "type": "segment", "material": "m"}"#,
        );
        assert_eq!(at, "walls[1].radius");
        assert!(
            m.contains("does not belong to a wall of type segment (its fields: a, b)"),
            "{m}"
        );
    }

    #[test]
    fn a_wrong_value_keeps_its_line_and_field() {
        let (line, at, m) = parse_error(
            r#"{"type": "arc", "center": [0, 0], "radius": "x", "start": 0, "sweep": 1, "material": "m"}"#,
        );
        assert_eq!((line, at.as_str()), (4, "walls[1].radius"));
        assert!(m.contains("expected a number"), "{m}");
        let (_, at, m) = parse_error("3");
        assert_eq!(at, "walls[1]");
        assert!(m.contains("expected a wall object"), "{m}");
    }

    #[test]
    fn every_type_writes_back_the_bytes_it_read() {
        for wall in [
            r#"{"type": "segment", "material": "m", "name": "floor", "a": [0.0, 0.0], "b": [1.0, 0.0], "until": 0.5}"#,
            r#"{"type": "polyline", "material": "m", "points": [[0.0, 0.0], [1.0, 0.0]], "closed": false}"#,
            r#"{"type": "arc", "material": "m", "center": [0.0, 0.0], "radius": 1.0, "start": 0.0, "sweep": 3.0}"#,
            r#"{"type": "plane", "material": "m", "point": [0.0, 0.0], "normal": [0.0, 1.0], "from": 0.1}"#,
            r#"{"type": "spline", "material": "m", "points": [[0.0, 0.0], [1.0, 1.0]], "end_condition": "clamped", "end_tangent": [1.0, 0.0], "tolerance": 0.001}"#,
        ] {
            let text = scene_with(wall);
            let scene = Scene::from_json(&text).unwrap();
            // The same fields, in the same order, as the file's flat form writes them.
            let written = serde_json::to_string(&scene.walls[1]).unwrap();
            assert_eq!(written, wall.replace(": ", ":").replace(", ", ","));
            assert_eq!(Scene::from_json(&scene.to_json()).unwrap(), scene);
        }
    }
}
