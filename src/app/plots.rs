//! The plot panel: kinetic energy over time, and the tracked disc's speed and height.

use super::SandApp;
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
