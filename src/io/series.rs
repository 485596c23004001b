//! Probe series as CSV: one file per probe, a row per sample, the time first.

use crate::sim::probes::Recorder;
use std::io::Write;
use std::path::{Path, PathBuf};

/// File name of probe `k` named `name`.
pub fn file_name(k: usize, name: &str) -> String {
    format!("probe_{k:02}_{name}.csv")
}

/// Writes every probe of `rec` into `dir`, with `names` for the file names; returns the paths.
pub fn write_all(rec: &Recorder, names: &[String], dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut paths = Vec::new();
    for (k, probe) in rec.probes.iter().enumerate() {
        let path = dir.join(file_name(k, &names[k]));
        let mut f = std::io::BufWriter::new(std::fs::File::create(&path)?);
        if let Some(centres) = probe.bin_centres() {
            let c: Vec<String> = centres.iter().map(|c| format!("{c}")).collect();
            writeln!(f, "# bin centres (m): {}", c.join(" "))?;
        }
        writeln!(f, "time,{}", probe.columns().join(","))?;
        for (t, row) in rec.times.iter().zip(&rec.samples[k]) {
            let r: Vec<String> = row.iter().map(|v| format!("{v}")).collect();
            writeln!(f, "{t},{}", r.join(","))?;
        }
        f.flush()?;
        paths.push(path);
    }
    Ok(paths)
}
