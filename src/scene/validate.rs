//! Checks of a parsed scene: every value in range, every name defined, every wall complete.
//! Each error names the element and the field (`walls[2].radius`).

use super::DampingSpec;
use super::error::num;
use super::{
    DiscSpec, GeneratorSpec, MaterialSpec, Scene, SceneError, VERSION, WallKind, WallSpec,
};
use glam::DVec2;
use std::f64::consts::TAU;

/// Largest number of discs a scene may hold, listed and generated together (a typo of
/// `n: 1e9` must not eat the memory): checked before anything is allocated.
pub const MAX_GENERATED: usize = 20_000_000;

/// The unit vector along `n`, for any finite non-zero `n`: scaled by its largest component
/// first, so that neither `[0, 1e308]` (whose length overflows) nor `[0, 1e-200]` (whose
/// square underflows) is lost.
pub fn unit_normal(n: DVec2) -> Option<DVec2> {
    let m = n.x.abs().max(n.y.abs());
    if !(m > 0.0 && m.is_finite()) {
        return None;
    }
    let s = n / m;
    Some(s / s.length())
}

/// Number of discs the scene builds into, saturating (generators' `n * m` may overflow).
pub fn disc_total(scene: &Scene) -> usize {
    scene.generators.iter().fold(scene.discs.len(), |t, g| {
        t.saturating_add(g.n.saturating_mul(g.m))
    })
}

type Check = Result<(), SceneError>;

fn finite(at: &str, x: f64) -> Check {
    if x.is_finite() {
        Ok(())
    } else {
        Err(SceneError::invalid(
            at,
            format!("must be a finite number, got {}", num(x)),
        ))
    }
}

fn positive(at: &str, x: f64) -> Check {
    finite(at, x)?;
    if x > 0.0 {
        Ok(())
    } else {
        Err(SceneError::invalid(
            at,
            format!("must be positive, got {}", num(x)),
        ))
    }
}

fn non_negative(at: &str, x: f64) -> Check {
    finite(at, x)?;
    if x >= 0.0 {
        Ok(())
    } else {
        Err(SceneError::invalid(
            at,
            format!("must not be negative, got {}", num(x)),
        ))
    }
}

fn point(at: &str, p: DVec2) -> Check {
    if p.is_finite() {
        Ok(())
    } else {
        Err(SceneError::invalid(
            at,
            format!("must be finite, got [{}, {}]", num(p.x), num(p.y)),
        ))
    }
}

fn restitution(at: &str, e: f64) -> Check {
    positive(at, e)?;
    if e <= 1.0 {
        Ok(())
    } else {
        Err(SceneError::invalid(
            at,
            format!("must be in (0, 1], got {}", num(e)),
        ))
    }
}

fn material_name(scene: &Scene, at: &str, name: &str) -> Check {
    if scene.materials.contains_key(name) {
        Ok(())
    } else {
        let known: Vec<&str> = scene.materials.keys().map(String::as_str).collect();
        Err(SceneError::invalid(
            at,
            format!("unknown material `{name}` (defined: {})", known.join(", ")),
        ))
    }
}

fn material(at: &str, m: &MaterialSpec) -> Check {
    positive(&format!("{at}.density"), m.density)?;
    positive(&format!("{at}.kn"), m.kn)?;
    positive(&format!("{at}.kt"), m.kt)?;
    non_negative(&format!("{at}.friction"), m.friction)?;
    restitution(&format!("{at}.restitution"), m.restitution)?;
    non_negative(&format!("{at}.rolling_friction"), m.rolling_friction)
}

fn disc(scene: &Scene, at: &str, d: &DiscSpec) -> Check {
    point(&format!("{at}.pos"), d.pos)?;
    positive(&format!("{at}.radius"), d.radius)?;
    material_name(scene, &format!("{at}.material"), &d.material)?;
    if let Some(rho) = d.density {
        positive(&format!("{at}.density"), rho)?;
    }
    point(&format!("{at}.vel"), d.vel)?;
    finite(&format!("{at}.omega"), d.omega)?;
    finite(&format!("{at}.angle"), d.angle)?;
    if let Some(f) = d.force {
        point(&format!("{at}.force"), f)?;
    }
    if let Some(t) = d.torque {
        finite(&format!("{at}.torque"), t)?;
    }
    Ok(())
}

fn generator(scene: &Scene, at: &str, g: &GeneratorSpec) -> Check {
    if g.n == 0 || g.m == 0 {
        return Err(SceneError::invalid(
            format!("{at}.n"),
            format!(
                "needs at least one column and one row, got n = {}, m = {}",
                g.n, g.m
            ),
        ));
    }
    if g.n.saturating_mul(g.m) > MAX_GENERATED {
        return Err(SceneError::invalid(
            format!("{at}.n"),
            format!(
                "{} x {} discs is above the limit of {MAX_GENERATED}",
                g.n, g.m
            ),
        ));
    }
    point(&format!("{at}.origin"), g.origin)?;
    let [rmin, rmax] = g.radius;
    positive(&format!("{at}.radius[0]"), rmin)?;
    positive(&format!("{at}.radius[1]"), rmax)?;
    if rmin > rmax {
        return Err(SceneError::invalid(
            format!("{at}.radius"),
            format!("Rmin {} is above Rmax {}", num(rmin), num(rmax)),
        ));
    }
    if let Some([dmin, dmax]) = g.density {
        positive(&format!("{at}.density[0]"), dmin)?;
        positive(&format!("{at}.density[1]"), dmax)?;
        if dmin > dmax {
            return Err(SceneError::invalid(
                format!("{at}.density"),
                format!("minimum {} is above maximum {}", num(dmin), num(dmax)),
            ));
        }
    }
    point(&format!("{at}.vel"), g.vel)?;
    material_name(scene, &format!("{at}.material"), &g.material)
}

/// The fields each kind of wall takes, beyond the common ones.
fn wall_fields(kind: WallKind) -> &'static [&'static str] {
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

fn require<'a, T>(at: &str, field: &str, v: &'a Option<T>) -> Result<&'a T, SceneError> {
    v.as_ref()
        .ok_or_else(|| SceneError::invalid(format!("{at}.{field}"), "missing field"))
}

fn wall(scene: &Scene, at: &str, w: &WallSpec) -> Check {
    let given = [
        ("a", w.a.is_some()),
        ("b", w.b.is_some()),
        ("points", w.points.is_some()),
        ("closed", w.closed.is_some()),
        ("center", w.center.is_some()),
        ("radius", w.radius.is_some()),
        ("start", w.start.is_some()),
        ("sweep", w.sweep.is_some()),
        ("point", w.point.is_some()),
        ("normal", w.normal.is_some()),
        ("start_condition", w.start_condition.is_some()),
        ("end_condition", w.end_condition.is_some()),
        ("start_tangent", w.start_tangent.is_some()),
        ("end_tangent", w.end_tangent.is_some()),
        ("parametrisation", w.parametrisation.is_some()),
        ("tolerance", w.tolerance.is_some()),
        ("curvature", w.curvature.is_some()),
    ];
    let allowed = wall_fields(w.kind);
    for (field, present) in given {
        if present && !allowed.contains(&field) {
            return Err(SceneError::invalid(
                format!("{at}.{field}"),
                format!(
                    "does not belong to a wall of type {} (its fields: {})",
                    format!("{:?}", w.kind).to_lowercase(),
                    allowed.join(", ")
                ),
            ));
        }
    }
    material_name(scene, &format!("{at}.material"), &w.material)?;
    match w.kind {
        WallKind::Segment => {
            let a = *require(at, "a", &w.a)?;
            let b = *require(at, "b", &w.b)?;
            point(&format!("{at}.a"), a)?;
            point(&format!("{at}.b"), b)?;
            if a == b {
                return Err(SceneError::invalid(
                    format!("{at}.b"),
                    "equals a: zero length",
                ));
            }
        }
        WallKind::Polyline => {
            let pts = require(at, "points", &w.points)?;
            let closed = w.closed.unwrap_or(false);
            let least = if closed { 3 } else { 2 };
            if pts.len() < least {
                return Err(SceneError::invalid(
                    format!("{at}.points"),
                    format!("needs at least {least} points, got {}", pts.len()),
                ));
            }
            for (k, p) in pts.iter().enumerate() {
                point(&format!("{at}.points[{k}]"), *p)?;
                let next = (k + 1) % pts.len();
                if (next > k || closed) && pts[next] == *p {
                    return Err(SceneError::invalid(
                        format!("{at}.points[{next}]"),
                        format!("repeats point {k}: zero-length segment"),
                    ));
                }
            }
        }
        WallKind::Arc => {
            point(&format!("{at}.center"), *require(at, "center", &w.center)?)?;
            positive(&format!("{at}.radius"), *require(at, "radius", &w.radius)?)?;
            finite(&format!("{at}.start"), *require(at, "start", &w.start)?)?;
            let sweep = *require(at, "sweep", &w.sweep)?;
            positive(&format!("{at}.sweep"), sweep)?;
            if sweep > TAU * (1.0 + 1e-12) {
                return Err(SceneError::invalid(
                    format!("{at}.sweep"),
                    format!("must be at most 2 pi, got {}", num(sweep)),
                ));
            }
        }
        WallKind::Spline => {
            super::spline::polyline(at, w)?;
        }
        WallKind::Plane => {
            point(&format!("{at}.point"), *require(at, "point", &w.point)?)?;
            let n = *require(at, "normal", &w.normal)?;
            point(&format!("{at}.normal"), n)?;
            if unit_normal(n).is_none() {
                return Err(SceneError::invalid(format!("{at}.normal"), "is zero"));
            }
        }
    }
    for (field, t) in [("from", w.from), ("until", w.until)] {
        if let Some(t) = t {
            finite(&format!("{at}.{field}"), t)?;
        }
    }
    if let (Some(from), Some(until)) = (w.from, w.until)
        && from >= until
    {
        return Err(SceneError::invalid(
            format!("{at}.until"),
            format!("{} is not after from = {}", num(until), num(from)),
        ));
    }
    if let Some(m) = &w.motion {
        point(&format!("{at}.motion.velocity"), m.velocity)?;
        finite(&format!("{at}.motion.omega"), m.omega)?;
        point(&format!("{at}.motion.pivot"), m.pivot)?;
        finite(&format!("{at}.motion.from"), m.from)?;
        if let Some(u) = m.until {
            finite(&format!("{at}.motion.until"), u)?;
            if u <= m.from {
                return Err(SceneError::invalid(
                    format!("{at}.motion.until"),
                    format!("{} is not after motion.from = {}", num(u), num(m.from)),
                ));
            }
        }
    }
    Ok(())
}

/// Checks every value of `scene`; the first problem found is returned.
pub fn validate(scene: &Scene) -> Check {
    if scene.version != VERSION {
        return Err(SceneError::invalid(
            "version",
            format!("this build reads version {VERSION}, got {}", scene.version),
        ));
    }
    super::polygons::validate(scene)?;
    point("gravity", scene.gravity)?;
    let s = &scene.settings;
    if let Some(dt) = s.dt {
        positive("settings.dt", dt)?;
    }
    positive("settings.dt_safety", s.dt_safety)?;
    if s.dt_safety > 1.0 && !s.allow_unstable_dt {
        return Err(SceneError::invalid(
            "settings.dt_safety",
            format!(
                "{} is above 1: the step would exceed the critical one",
                num(s.dt_safety)
            ),
        ));
    }
    positive("settings.max_overlap", s.max_overlap)?;
    positive("settings.max_step_motion", s.max_step_motion)?;
    non_negative("settings.neighbour_skin", s.neighbour_skin)?;
    if let Some(v) = s.max_speed {
        positive("settings.max_speed", v)?;
    }
    non_negative("settings.max_initial_overlap", s.max_initial_overlap)?;
    // Beyond a radius, a disc's centre is inside the other and the contact normal means
    // nothing; it also bounds how many discs can crowd round one in a sound run (the memory
    // of the neighbour list). `max_initial_overlap` is left free (a bench sets 1 to accept any
    // packing): discs crowded onto one place are refused whatever it says.
    if s.max_overlap > 1.0 {
        return Err(SceneError::invalid(
            "settings.max_overlap",
            format!(
                "must be at most 1 (a whole radius), got {}",
                num(s.max_overlap)
            ),
        ));
    }
    match s.damping {
        Some(DampingSpec::Local { alpha }) => {
            non_negative("settings.damping.alpha", alpha)?;
            if alpha >= 1.0 {
                return Err(SceneError::invalid(
                    "settings.damping.alpha",
                    format!("must be below 1, got {}", num(alpha)),
                ));
            }
        }
        Some(DampingSpec::Viscous { c }) => non_negative("settings.damping.c", c)?,
        Some(DampingSpec::Rayleigh { mass, stiffness }) => {
            non_negative("settings.damping.mass", mass)?;
            non_negative("settings.damping.stiffness", stiffness)?;
        }
        Some(DampingSpec::AutoGlobal { ratio } | DampingSpec::AutoLocal { ratio }) => {
            positive("settings.damping.ratio", ratio)?;
        }
        None => {}
    }
    if scene.materials.len() > u16::MAX as usize {
        return Err(SceneError::invalid("materials", "too many materials"));
    }
    for (name, m) in &scene.materials {
        material(&format!("materials.{name}"), m)?;
    }
    for (k, p) in scene.pairs.iter().enumerate() {
        let at = format!("pairs[{k}]");
        for (q, name) in p.materials.iter().enumerate() {
            material_name(scene, &format!("{at}.materials[{q}]"), name)?;
        }
        for (field, v) in [("kn", p.kn), ("kt", p.kt)] {
            if let Some(v) = v {
                positive(&format!("{at}.{field}"), v)?;
            }
        }
        for (field, v) in [
            ("friction", p.friction),
            ("rolling_friction", p.rolling_friction),
        ] {
            if let Some(v) = v {
                non_negative(&format!("{at}.{field}"), v)?;
            }
        }
        if let Some(e) = p.restitution {
            restitution(&format!("{at}.restitution"), e)?;
        }
    }
    for (k, d) in scene.discs.iter().enumerate() {
        disc(scene, &format!("discs[{k}]"), d)?;
    }
    for (k, w) in scene.walls.iter().enumerate() {
        wall(scene, &format!("walls[{k}]"), w)?;
    }
    for (k, g) in scene.generators.iter().enumerate() {
        generator(scene, &format!("generators[{k}]"), g)?;
    }
    let total = disc_total(scene);
    if total > MAX_GENERATED {
        return Err(SceneError::invalid(
            if scene.generators.is_empty() {
                "discs"
            } else {
                "generators"
            },
            format!(
                "the scene would hold {total} discs ({} listed and {} generators), above the \
                 limit of {MAX_GENERATED}",
                scene.discs.len(),
                scene.generators.len()
            ),
        ));
    }
    if s.probe_every == 0 {
        return Err(SceneError::invalid(
            "settings.probe_every",
            "must be at least 1",
        ));
    }
    super::probes::probes(scene, total)?;
    if let Some(st) = &scene.state {
        finite("state.time", st.time)?;
        let n = scene.discs.len();
        for (k, c) in st.contacts.iter().enumerate() {
            if c.i >= n || c.j >= n || c.i >= c.j {
                return Err(SceneError::invalid(
                    format!("state.contacts[{k}]"),
                    format!("discs {} and {} are not a pair of the {n} discs", c.i, c.j),
                ));
            }
        }
        for (k, c) in st.wall_contacts.iter().enumerate() {
            if c.disc >= n || c.wall >= scene.walls.len() {
                return Err(SceneError::invalid(
                    format!("state.wall_contacts[{k}]"),
                    format!("disc {} or wall {} does not exist", c.disc, c.wall),
                ));
            }
        }
    }
    Ok(())
}
