//! `sand bench --quick` on a tiny size, so that the bench's code path cannot rot: every table
//! printed, every CSV and the report written; and the polygon race of `sand bench --polygons
//! --lammps` on a small pile. (Speed itself is not judged here.)

mod common;
#[path = "common/lammps.rs"]
mod lammps_common;

use common::Scratch;
use sand::bench::polygons::{self, Kind};
use std::process::Command;

#[test]
fn quick_bench_prints_and_writes_every_table() {
    let scratch = Scratch::new("bench");
    let out = scratch.path("out");
    let run = Command::new(env!("CARGO_BIN_EXE_sand"))
        .args([
            "bench",
            "--quick",
            "--max-n",
            "1000",
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .expect("running sand bench");
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    for title in [
        "Speed against error: normal impact",
        "Speed against error: slip to roll",
        "Speed against error: elastic gas",
        "the cheapest setting per error level",
        "Scaling: the settled pile",
        "Detection: NBS against brute force",
        "Size ratio",
        "each term on and off",
        "Threads",
        "Memory: peak resident set",
        "Side by side with LAMMPS",
    ] {
        assert!(stdout.contains(title), "no table {title:?} in:\n{stdout}");
    }
    // NBS and brute force must agree on the pile.
    assert!(
        stdout.contains("| 1000 |") && stdout.contains("| true |"),
        "{stdout}"
    );
    let csvs = std::fs::read_dir(&out)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "csv")
        })
        .count();
    assert!(csvs >= 10, "{csvs} CSV files");
    assert!(out.join("report.md").exists());
}

/// The race of `sand bench --polygons --lammps` (src/bench/polygons.rs, `race`, which the
/// bench runs on its settled pile of 1000) on the lowest 60 polygons of the bench's lattice
/// for 100 steps: the table is produced; both rows name the same pile, sand's N and steps from
/// its world and LAMMPS's from LAMMPS's own output (its group `particles`, its loop's steps),
/// 100 steps rounded up to sand's seven timed blocks, 105; and the table says what differs,
/// the export's own DIFFERS lines. No rate is judged. Without `--lammps` the LAMMPS row says
/// it was not run.
#[test]
fn polygon_race_with_lammps_runs_the_same_pile_and_says_what_differs() {
    // The lattice's polygons as a document (what the bench's tile is before it settles).
    let lattice = polygons::lattice_scene(Kind::Polygons, false);
    let built = sand::scene::state::capture(&lattice, &sand::scene::build(&lattice).unwrap());
    let pile = polygons::tiled(&built, 60);
    assert_eq!(pile.polygons.len(), 60);
    let alone = polygons::race(&pile, 100, false);
    assert_eq!(alone.rows.len(), 2, "{}", alone.markdown());
    assert_eq!(
        alone.rows[1][5],
        "not run (sand bench --polygons --lammps runs it)"
    );
    if !lammps_common::have_lmp("polygon_race_with_lammps_runs_the_same_pile_and_says_what_differs")
    {
        return;
    }
    let t = polygons::race(&pile, 100, true);
    let md = t.markdown();
    assert!(t.title.starts_with("Side by side with LAMMPS"), "{md}");
    assert_eq!(t.rows.len(), 2, "{md}");
    let (sand, lammps) = (&t.rows[0], &t.rows[1]);
    assert_eq!(
        (sand[0].as_str(), lammps[0].as_str()),
        ("sand", "LAMMPS body/rounded/polygon")
    );
    assert_eq!(lammps[5], "measured in this run, one rank", "{md}");
    assert_eq!((sand[1].as_str(), sand[2].as_str()), ("60", "105"), "{md}");
    assert_eq!(
        (&lammps[1], &lammps[2]),
        (&sand[1], &sand[2]),
        "the same pile: {md}"
    );
    assert_ne!(lammps[3], "-", "{md}");
    // What differs: the export's list for this pile, every line of it.
    let w = sand::scene::build(&pile).unwrap();
    let e = sand::io::lammps_export::export(
        &pile,
        &w,
        &sand::io::lammps_export::ExportOptions {
            duration_s: 105.0 * w.settings().dt,
            dump_every: 105,
        },
    )
    .unwrap();
    assert!(e.differences().len() >= 4, "{:?}", e.differences());
    for d in e.differences() {
        assert!(
            t.note.contains(d.as_str()),
            "the table does not say {d:?}:\n{md}"
        );
    }
    for key in [
        "no Coulomb limit",
        "one c_n",
        "first two separate contacts",
        "frozen rods",
    ] {
        assert!(t.note.contains(key), "{key:?} not in:\n{md}");
    }
}
