//! Hard cases: divergence (docs/hard-cases.md).

use super::{critical_of, diverged, load, scene_path, world};
use crate::common::Scratch;
use serde_json::json;
use std::path::PathBuf;

#[test]
fn divergence_reports_step_disc_and_reason() {
    let v = load("divergence");
    let critical = critical_of(&json!({
        "version": 1, "gravity": v["gravity"], "materials": v["materials"],
        "discs": v["discs"], "walls": v["walls"]
    }));
    let mut w = world(&v);
    assert!(
        w.settings().dt > 2.0 * critical,
        "the step is forced above critical"
    );
    let d = diverged((0..1000).try_for_each(|_| w.step()));
    eprintln!(
        "divergence: dt / critical = {:.2}: {d}",
        w.settings().dt / critical
    );
    assert!(d.step > 0 && d.step < 1000 && d.disc < 3);
    assert!(!d.reason.is_empty());
}

#[test]
fn divergence_keeps_the_frames_already_written() {
    let scratch = Scratch::new("hard_divergence");
    let dir = scratch.path("frames");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_sand"))
        .args([
            "run",
            scene_path("divergence").to_str().unwrap(),
            "--steps",
            "1000",
        ])
        .args(["--every", "2", "--out", dir.to_str().unwrap(), "--quiet"])
        .output()
        .expect("sand runs");
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(3), "{stderr}");
    let step: u64 = stderr
        .split("diverged at step ")
        .nth(1)
        .and_then(|s| s.split_whitespace().next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no step in {stderr}"));
    assert!(stderr.contains("disc ") && stderr.contains(':'), "{stderr}");
    // Frame 0 at the start, then one every 2 steps completed before the failing one.
    let expected = 1 + (step - 1) / 2;
    let mut frames: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    frames.sort();
    eprintln!(
        "divergence (CLI): {} frames kept: {}",
        frames.len(),
        stderr.trim()
    );
    assert_eq!(frames.len() as u64, expected, "{frames:?}");
    for f in &frames {
        assert_eq!(
            f.extension().unwrap(),
            "csv",
            "no temporary file left: {f:?}"
        );
        let text = std::fs::read_to_string(f).unwrap();
        let rows: Vec<&str> = text.lines().skip(1).collect();
        assert_eq!(rows.len(), 3, "{f:?} complete");
        for row in rows {
            assert!(
                row.split(',')
                    .all(|x| x.parse::<f64>().is_ok_and(f64::is_finite)),
                "{row}"
            );
        }
    }
}

#[test]
fn advance_stops_on_the_divergence_that_single_steps_give() {
    // `World::advance` does each kick and the next drift in one pass; on a divergence it must
    // report the step, the disc and the reason that one step at a time reports.
    let v = load("divergence");
    let mut one = world(&v);
    let single = diverged((0..1000).try_for_each(|_| one.step()));
    let mut many = world(&v);
    let stretch = diverged(many.advance(1000));
    assert_eq!(
        (stretch.step, stretch.disc, &stretch.reason),
        (single.step, single.disc, &single.reason)
    );
    assert_eq!(stretch.time.to_bits(), single.time.to_bits());
    // The disc at fault is left as its kick left it.
    let (a, b) = (&one.discs(), &many.discs());
    let i = single.disc;
    assert_eq!(
        [a.pos[i].x, a.pos[i].y, a.vel[i].x, a.vel[i].y].map(f64::to_bits),
        [b.pos[i].x, b.pos[i].y, b.vel[i].x, b.vel[i].y].map(f64::to_bits)
    );
}
