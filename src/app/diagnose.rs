//! Why a document does not build, said in the modeller's terms: a disc that the first
//! evaluation finds too deep in a wall or in another disc is an initial overlap, named with
//! the wall (and the spline or polyline segment) or the disc it overlaps, not a divergence.

use crate::scene::{Scene, SceneError, WallShape, build};
use crate::sim::{SimError, walls};

/// The message for `err`, the reason `doc` does not build.
pub fn explain(doc: &Scene, err: &SceneError) -> String {
    if let SceneError::Sim(SimError::Diverged(d)) = err
        && d.step == 0
        && let Some(what) = initial_overlap(doc, d.disc)
    {
        return what;
    }
    err.to_string()
}

/// The deepest overlap of disc `disc` (of the discs `doc` builds) with a wall or another disc.
fn initial_overlap(doc: &Scene, disc: usize) -> Option<String> {
    let index = build::material_indices(doc);
    let discs = build::discs(doc, &index);
    if disc >= discs.len() {
        return None;
    }
    let (p, r) = (discs.pos[disc], discs.radius[disc]);
    // (depth as a fraction of the smaller radius, what)
    let mut worst: Option<(f64, String)> = None;
    let mut consider = |depth: f64, what: String| {
        if depth > 0.0 && worst.as_ref().is_none_or(|(d, _)| depth > *d) {
            worst = Some((depth, what));
        }
    };
    for (k, w) in doc.walls.iter().enumerate() {
        let Ok(wall) = build::wall(&format!("walls[{k}]"), w, 0) else {
            continue;
        };
        let (prims, _) = walls::compile(&[wall]);
        for (s, prim) in prims.iter().enumerate() {
            let depth = (r - prim.shape.foot(p).distance) / r;
            let name = w
                .name
                .as_ref()
                .map(|n| format!(" \"{n}\""))
                .unwrap_or_default();
            let kind = format!("{:?}", w.kind()).to_lowercase();
            let part = match w.shape {
                WallShape::Spline(_) | WallShape::Polyline { .. } => {
                    format!(", segment {s} of {}", prims.len())
                }
                _ => String::new(),
            };
            consider(depth, format!("wall {k} ({kind}{name}{part})"));
        }
    }
    for j in (0..discs.len()).filter(|&j| j != disc) {
        let rj = discs.radius[j];
        let depth = (r + rj - p.distance(discs.pos[j])) / r.min(rj);
        consider(depth, format!("disc {j}"));
    }
    let (depth, what) = worst?;
    Some(format!(
        "initial overlap: disc {disc} at ({:.4}, {:.4}) m overlaps {what} by {:.1}% of the \
         radius at the start (the run stops above {:.0}%); move or remove the disc, or the wall",
        p.x,
        p.y,
        100.0 * depth,
        100.0 * doc.settings.max_overlap
    ))
}
