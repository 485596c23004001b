//! The plot panel: kinetic energy over time, the tracked disc's speed and height, and the
//! scene's probes live (time series as lines, profiles as curves of the latest sample).

use super::SandApp;
use crate::sim::probes::Recorder;
use egui_plot::{Legend, Line, Plot, PlotPoints};

fn points(t: &[f64], v: &[f64]) -> PlotPoints<'static> {
    t.iter()
        .zip(v)
        .filter(|(_, y)| y.is_finite())
        .map(|(x, y)| [*x, *y])
        .collect()
}

impl SandApp {
    pub(super) fn plots(&mut self, ui: &mut egui::Ui) {
        let recorder = if self.loaded {
            self.runner.probes().lock().ok().map(|r| r.clone())
        } else {
            None
        };
        if let Some(rec) = recorder.filter(|r| !r.probes.is_empty()) {
            ui.horizontal(|ui| {
                ui.label(format!(
                    "{} probes, {} samples",
                    rec.probes.len(),
                    rec.times.len()
                ));
                if ui.button("Export probes (CSV)").clicked() {
                    self.export_probes(&rec);
                }
            });
            egui::ScrollArea::horizontal().show(ui, |ui| {
                ui.horizontal(|ui| {
                    for k in 0..rec.probes.len() {
                        probe_plot(ui, &rec, k, rec.probes[k].name());
                    }
                });
            });
            ui.separator();
        }
        let s = &self.series;
        ui.horizontal(|ui| {
            let width = (ui.available_width() / 2.0 - 8.0).max(100.0);
            let height = ui.available_height().max(80.0);
            ui.vertical(|ui| {
                Plot::new("kinetic")
                    .width(width)
                    .height(height)
                    .legend(Legend::default())
                    .x_axis_label("t (s)")
                    .show(ui, |p| {
                        p.line(Line::new("kinetic energy (J)", points(&s.time, &s.kinetic)));
                    });
            });
            ui.vertical(|ui| {
                Plot::new("tracked")
                    .width(width)
                    .height(height)
                    .legend(Legend::default())
                    .x_axis_label("t (s)")
                    .show(ui, |p| {
                        p.line(Line::new(
                            "tracked speed (m/s)",
                            points(&s.time, &s.tracked_speed),
                        ));
                        p.line(Line::new(
                            "tracked height (m)",
                            points(&s.time, &s.tracked_height),
                        ));
                    });
            });
        });
    }
}

/// One probe's plot: its columns over time, or its latest profile over the bins.
fn probe_plot(ui: &mut egui::Ui, rec: &Recorder, k: usize, name: &str) {
    let columns = rec.probes[k].columns();
    let plot = Plot::new(("probe", k))
        .width(260.0)
        .height(140.0)
        .legend(Legend::default());
    match rec.probes[k].bin_centres() {
        Some(centres) => {
            let last = rec.samples[k].last().cloned().unwrap_or_default();
            plot.x_axis_label(format!("{name} bins (m)")).show(ui, |p| {
                let pts: PlotPoints = centres
                    .iter()
                    .zip(&last)
                    .filter(|(_, v)| v.is_finite())
                    .map(|(x, v)| [*x, *v])
                    .collect();
                p.line(Line::new(format!("{name} (latest)"), pts));
            });
        }
        None => {
            plot.x_axis_label("t (s)").show(ui, |p| {
                for (c, col) in columns.iter().enumerate() {
                    let pts: PlotPoints = rec
                        .times
                        .iter()
                        .zip(&rec.samples[k])
                        .filter(|(_, row)| row[c].is_finite())
                        .map(|(t, row)| [*t, row[c]])
                        .collect();
                    p.line(Line::new(format!("{name} {col}"), pts));
                }
            });
        }
    }
}

impl SandApp {
    /// Writes the probes' series as CSV into the typed path (a folder) or a folder the user
    /// picks.
    fn export_probes(&mut self, rec: &Recorder) {
        let dir = if self.typed_path.trim().is_empty() {
            rfd::FileDialog::new().pick_folder()
        } else {
            Some(std::path::PathBuf::from(self.typed_path.trim()))
        };
        let Some(dir) = dir else {
            return;
        };
        let names: Vec<String> = self
            .doc
            .probes
            .iter()
            .map(|p| p.name().to_string())
            .collect();
        let result = std::fs::create_dir_all(&dir)
            .and_then(|_| crate::io::series::write_all(rec, &names, &dir));
        match result {
            Ok(paths) => self.report(format!(
                "wrote {} probe series into {}",
                paths.len(),
                dir.display()
            )),
            Err(e) => self.report(format!("exporting the probes failed: {e}")),
        }
    }
}
