//! Tables of the bench: printed as Markdown and written as CSV and Markdown files.

use std::fmt::Write as _;
use std::path::Path;

/// A table with a title, column names and rows of cells.
#[derive(Clone, Debug, Default)]
pub struct Table {
    /// Title, also the file stem.
    pub title: String,
    /// What the table means, printed under the title.
    pub note: String,
    /// Column names.
    pub columns: Vec<String>,
    /// Rows.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// An empty table.
    pub fn new(title: &str, note: &str, columns: &[&str]) -> Self {
        Self {
            title: title.into(),
            note: note.into(),
            columns: columns.iter().map(|c| c.to_string()).collect(),
            rows: Vec::new(),
        }
    }

    /// Adds a row.
    pub fn row(&mut self, cells: Vec<String>) {
        self.rows.push(cells);
    }

    /// The table as Markdown.
    pub fn markdown(&self) -> String {
        let mut s = format!("### {}\n\n", self.title);
        if !self.note.is_empty() {
            let _ = writeln!(s, "{}\n", self.note);
        }
        let _ = writeln!(s, "| {} |", self.columns.join(" | "));
        let _ = writeln!(s, "|{}", "---|".repeat(self.columns.len()));
        for r in &self.rows {
            let _ = writeln!(s, "| {} |", r.join(" | "));
        }
        s
    }

    /// The table as CSV.
    pub fn csv(&self) -> String {
        let mut s = self.columns.join(",") + "\n";
        for r in &self.rows {
            s += &(r.join(",") + "\n");
        }
        s
    }

    /// A file stem from the title.
    pub fn stem(&self) -> String {
        self.title
            .to_lowercase()
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
            .collect::<String>()
            .split('_')
            .filter(|p| !p.is_empty())
            .collect::<Vec<_>>()
            .join("_")
    }
}

/// Writes every table as CSV, and all of them as one Markdown report, into `dir`.
pub fn write(tables: &[Table], header: &str, dir: &Path) -> std::io::Result<()> {
    std::fs::create_dir_all(dir)?;
    let mut md = String::from(header);
    for t in tables {
        std::fs::write(dir.join(format!("{}.csv", t.stem())), t.csv())?;
        md.push('\n');
        md.push_str(&t.markdown());
    }
    std::fs::write(dir.join("report.md"), md)
}

/// A number with 3 significant digits.
pub fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x:.3e}")
    } else {
        "-".into()
    }
}
