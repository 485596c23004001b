//! `sand bench --quick` on a tiny size, so that the bench's code path cannot rot: every table
//! printed, every CSV and the report written. (Speed itself is not judged here.)

mod common;

use common::Scratch;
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
