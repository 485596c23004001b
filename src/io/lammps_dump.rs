//! Reading LAMMPS text dumps (`dump custom`, `ITEM:` blocks), as LAMMPS writes them and as
//! [`super::lammps`] does: one file or a series of files, each holding one or more frames.
//!
//! A series is first indexed ([`DumpIndex::open`]): the header of every block (timestep, time,
//! number of atoms, where its atom lines start) without the atoms, so that a series of a
//! million discs per frame is opened at the cost of reading it once and holds one frame in
//! memory at a time ([`DumpIndex::frame`]). Columns are found by name: `id`, `x`, `y` are
//! required (unscaled coordinates: `dump custom ... x y`), `type`, `vx`, `vy`, `radius`,
//! `omegaz`, `mass` are read when present, and for polygons `angle` (sand's dump), `angmomz`
//! and the quaternion (`c_quat[1..4]` or `quatw quati quatj quatk`, LAMMPS's bodies). Atoms are sorted by `id` in a frame, whatever order
//! the ranks of an MPI run wrote them in.

use glam::DVec2;
use std::io::{BufRead, BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

/// What can go wrong reading a dump.
#[derive(Debug, thiserror::Error)]
pub enum DumpError {
    /// A file could not be read.
    #[error("{path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The system's message.
        message: String,
    },
    /// The text is not a dump as expected.
    #[error("{path}: line {line}: {message}")]
    Format {
        /// The file.
        path: String,
        /// Line number, from 1.
        line: usize,
        /// What was wrong.
        message: String,
    },
    /// No frame in the files given.
    #[error("no frame in {0}")]
    Empty(String),
}

/// Where one frame is, and its header.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameRef {
    /// The file holding it.
    pub path: PathBuf,
    /// Byte offset of its first atom line.
    pub offset: u64,
    /// Line number of its first atom line (from 1), for messages.
    pub line: usize,
    /// Timestep.
    pub step: u64,
    /// Simulated time (s), when the dump has `ITEM: TIME` (`dump_modify time yes`).
    pub time: Option<f64>,
    /// Number of atoms.
    pub atoms: usize,
    /// Names of the columns of the atom lines.
    pub columns: Vec<String>,
    /// Box bounds, x and y (m).
    pub bounds: [DVec2; 2],
}

/// One frame: the atoms sorted by id.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Frame {
    /// Timestep.
    pub step: u64,
    /// Simulated time (s), if the dump has it.
    pub time: Option<f64>,
    /// Atom ids, increasing.
    pub id: Vec<u64>,
    /// Atom types (1 when the dump has no `type` column).
    pub kind: Vec<u32>,
    /// Centres (m).
    pub pos: Vec<DVec2>,
    /// Velocities (m/s); zero when the dump has none.
    pub vel: Vec<DVec2>,
    /// Spins about z (rad/s); zero when the dump has none.
    pub omega: Vec<f64>,
    /// Radii (m); `None` when the dump has no `radius` column.
    pub radius: Option<Vec<f64>>,
    /// Masses (kg), when the dump has them.
    pub mass: Option<Vec<f64>>,
    /// Angles about z (rad), when the dump has an `angle` column (sand's dump of polygons).
    pub angle: Option<Vec<f64>>,
    /// Angular momenta about z, when the dump has `angmomz` (LAMMPS's bodies).
    pub angmom: Option<Vec<f64>>,
    /// Orientation quaternions `w i j k`, when the dump has `c_quat[1]` to `c_quat[4]` (the
    /// body export's `compute property/atom quatw quati quatj quatk`) or `quatw` to `quatk`.
    pub quat: Option<Vec<[f64; 4]>>,
}

impl Frame {
    /// Number of atoms.
    pub fn len(&self) -> usize {
        self.id.len()
    }

    /// True without atoms.
    pub fn is_empty(&self) -> bool {
        self.id.is_empty()
    }
}

/// The frames of a dump series, in timestep order.
#[derive(Clone, Debug, Default)]
pub struct DumpIndex {
    /// Every frame, sorted by timestep; a timestep written twice keeps its last copy.
    pub frames: Vec<FrameRef>,
}

fn io_err(path: &Path, e: std::io::Error) -> DumpError {
    DumpError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Reads lines and counts them and their bytes.
struct Lines<R> {
    inner: R,
    path: PathBuf,
    line: usize,
    offset: u64,
    buf: String,
}

impl<R: BufRead> Lines<R> {
    /// The next line, trimmed, or `None` at the end.
    fn next(&mut self) -> Result<Option<&str>, DumpError> {
        self.buf.clear();
        let n = self
            .inner
            .read_line(&mut self.buf)
            .map_err(|e| io_err(&self.path, e))?;
        if n == 0 {
            return Ok(None);
        }
        self.line += 1;
        self.offset += n as u64;
        Ok(Some(self.buf.trim()))
    }

    /// Skips `n` lines without decoding them (the index passes over the atoms this way);
    /// returns how many there were before the end.
    fn skip(&mut self, n: usize) -> Result<usize, DumpError> {
        let mut done = 0;
        while done < n {
            let buf = self.inner.fill_buf().map_err(|e| io_err(&self.path, e))?;
            if buf.is_empty() {
                break;
            }
            let mut used = buf.len();
            for (k, &b) in buf.iter().enumerate() {
                if b == b'\n' {
                    done += 1;
                    if done == n {
                        used = k + 1;
                        break;
                    }
                }
            }
            self.inner.consume(used);
            self.offset += used as u64;
        }
        self.line += done;
        Ok(done)
    }

    fn error(&self, message: impl Into<String>) -> DumpError {
        DumpError::Format {
            path: self.path.display().to_string(),
            line: self.line,
            message: message.into(),
        }
    }

    /// The next line, which must exist.
    fn need(&mut self, what: &str) -> Result<String, DumpError> {
        match self.next()? {
            Some(l) => Ok(l.to_string()),
            None => Err(self.error(format!("the file ends where {what} was expected"))),
        }
    }

    fn parse<T: std::str::FromStr>(&mut self, what: &str) -> Result<T, DumpError> {
        let l = self.need(what)?;
        l.split_whitespace()
            .next()
            .and_then(|w| w.parse().ok())
            .ok_or_else(|| self.error(format!("expected {what}, got `{l}`")))
    }
}

impl DumpIndex {
    /// Indexes the frames of `paths` (files in any order; frames sorted by timestep).
    pub fn open(paths: &[PathBuf]) -> Result<Self, DumpError> {
        let mut frames = Vec::new();
        for p in paths {
            index_file(p, &mut frames)?;
        }
        // Stable: a timestep written twice (the end of one run and the start of the next)
        // keeps the copy read last.
        frames.sort_by_key(|f| f.step);
        let mut dedup: Vec<FrameRef> = Vec::with_capacity(frames.len());
        for f in frames {
            match dedup.last_mut() {
                Some(last) if last.step == f.step => *last = f,
                _ => dedup.push(f),
            }
        }
        if dedup.is_empty() {
            let names: Vec<String> = paths.iter().map(|p| p.display().to_string()).collect();
            return Err(DumpError::Empty(names.join(", ")));
        }
        Ok(Self { frames: dedup })
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// True without frames (never, once opened).
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }

    /// Reads frame `k`.
    pub fn frame(&self, k: usize) -> Result<Frame, DumpError> {
        read_frame(&self.frames[k])
    }
}

/// Indexes the blocks of one file.
fn index_file(path: &Path, out: &mut Vec<FrameRef>) -> Result<(), DumpError> {
    let file = std::fs::File::open(path).map_err(|e| io_err(path, e))?;
    let mut r = Lines {
        inner: BufReader::with_capacity(1 << 20, file),
        path: path.to_path_buf(),
        line: 0,
        offset: 0,
        buf: String::new(),
    };
    let (mut step, mut time, mut atoms, mut bounds) = (None, None, None, None);
    while let Some(l) = r.next()? {
        let l = l.to_string();
        if l.is_empty() {
            continue;
        }
        let Some(item) = l.strip_prefix("ITEM:") else {
            return Err(r.error(format!("expected an `ITEM:` line, got `{l}`")));
        };
        let item = item.trim().to_string();
        if item == "TIMESTEP" {
            step = Some(r.parse::<u64>("a timestep")?);
        } else if item == "TIME" {
            time = Some(r.parse::<f64>("a time")?);
        } else if item == "NUMBER OF ATOMS" {
            atoms = Some(r.parse::<usize>("a number of atoms")?);
        } else if item.starts_with("BOX BOUNDS") {
            // x, y and z lines (a triclinic box adds a tilt factor to each: ignored).
            let mut lohi = [[0.0; 2]; 3];
            for axis in &mut lohi {
                let l = r.need("box bounds")?;
                let v: Vec<f64> = l.split_whitespace().map_while(|w| w.parse().ok()).collect();
                if v.len() < 2 {
                    return Err(r.error(format!("expected two box bounds, got `{l}`")));
                }
                *axis = [v[0], v[1]];
            }
            bounds = Some([
                DVec2::new(lohi[0][0], lohi[1][0]),
                DVec2::new(lohi[0][1], lohi[1][1]),
            ]);
        } else if let Some(cols) = item.strip_prefix("ATOMS") {
            let columns: Vec<String> = cols.split_whitespace().map(String::from).collect();
            for need in ["id", "x", "y"] {
                if !columns.iter().any(|c| c == need) {
                    return Err(r.error(format!(
                        "the atoms have no `{need}` column (columns: {}); write the dump with \
                         `dump custom ... id type x y ...`",
                        columns.join(" ")
                    )));
                }
            }
            let (Some(s), Some(n)) = (step, atoms) else {
                return Err(r.error("an ATOMS block before its TIMESTEP and NUMBER OF ATOMS"));
            };
            let frame = FrameRef {
                path: path.to_path_buf(),
                offset: r.offset,
                line: r.line + 1,
                step: s,
                time,
                atoms: n,
                columns,
                bounds: bounds.unwrap_or([DVec2::ZERO, DVec2::ZERO]),
            };
            if r.skip(n)? < n {
                return Err(r.error(format!(
                    "the file ends within the atoms of timestep {s} ({n} expected)"
                )));
            }
            out.push(frame);
            (step, time, atoms, bounds) = (None, None, None, None);
        } else {
            return Err(r.error(format!("unknown item `ITEM: {item}`")));
        }
    }
    Ok(())
}

/// Reads the atoms of one frame.
///
/// Long for LAMMPS's dump layout read in order (header items, the columns' names, one row per
/// atom), each item's error placed at its line.
fn read_frame(f: &FrameRef) -> Result<Frame, DumpError> {
    let mut file = std::fs::File::open(&f.path).map_err(|e| io_err(&f.path, e))?;
    file.seek(SeekFrom::Start(f.offset))
        .map_err(|e| io_err(&f.path, e))?;
    let col = |name: &str| f.columns.iter().position(|c| c == name);
    let (id_c, x_c, y_c) = (col("id").unwrap_or(0), col("x"), col("y"));
    let (type_c, vx_c, vy_c, r_c, w_c, m_c) = (
        col("type"),
        col("vx"),
        col("vy"),
        col("radius"),
        col("omegaz"),
        col("mass"),
    );
    let (a_c, l_c) = (col("angle"), col("angmomz"));
    let q_c: Option<[usize; 4]> = ["c_quat[1]", "c_quat[2]", "c_quat[3]", "c_quat[4]"]
        .iter()
        .map(|c| col(c))
        .collect::<Option<Vec<_>>>()
        .or_else(|| {
            ["quatw", "quati", "quatj", "quatk"]
                .iter()
                .map(|c| col(c))
                .collect::<Option<Vec<_>>>()
        })
        .map(|v| [v[0], v[1], v[2], v[3]]);
    let qc = |k: usize| q_c.map(|q| q[k]);
    let n = f.atoms;
    let mut rows: Vec<(u64, u32, [f64; 13])> = Vec::with_capacity(n);
    let mut r = Lines {
        inner: BufReader::with_capacity(1 << 20, file.by_ref()),
        path: f.path.clone(),
        line: f.line - 1,
        offset: f.offset,
        buf: String::new(),
    };
    for _ in 0..n {
        let Some(l) = r.next()? else {
            return Err(r.error("the file ends within a frame"));
        };
        let fields: Vec<&str> = l.split_whitespace().collect();
        if fields.len() < f.columns.len() {
            let msg = format!(
                "{} values where the header names {} columns",
                fields.len(),
                f.columns.len()
            );
            return Err(r.error(msg));
        }
        let num = |c: Option<usize>| -> Result<f64, String> {
            match c {
                None => Ok(0.0),
                Some(c) => fields[c]
                    .parse::<f64>()
                    .map_err(|_| format!("`{}` is not a number ({})", fields[c], f.columns[c])),
            }
        };
        let parsed = (|| -> Result<(u64, u32, [f64; 13]), String> {
            let id = fields[id_c]
                .parse::<u64>()
                .map_err(|_| format!("`{}` is not an atom id", fields[id_c]))?;
            let kind = match type_c {
                None => 1,
                Some(c) => fields[c]
                    .parse::<u32>()
                    .map_err(|_| format!("`{}` is not an atom type", fields[c]))?,
            };
            Ok((
                id,
                kind,
                [
                    num(x_c)?,
                    num(y_c)?,
                    num(vx_c)?,
                    num(vy_c)?,
                    num(w_c)?,
                    num(r_c)?,
                    num(m_c)?,
                    num(a_c)?,
                    num(l_c)?,
                    num(qc(0))?,
                    num(qc(1))?,
                    num(qc(2))?,
                    num(qc(3))?,
                ],
            ))
        })();
        match parsed {
            Ok(row) => rows.push(row),
            Err(m) => return Err(r.error(m)),
        }
    }
    rows.sort_unstable_by_key(|r| r.0);
    if let Some(w) = rows.windows(2).find(|w| w[0].0 == w[1].0) {
        return Err(DumpError::Format {
            path: f.path.display().to_string(),
            line: f.line,
            message: format!("atom id {} appears twice in timestep {}", w[0].0, f.step),
        });
    }
    let mut out = Frame {
        step: f.step,
        time: f.time,
        id: Vec::with_capacity(n),
        kind: Vec::with_capacity(n),
        pos: Vec::with_capacity(n),
        vel: Vec::with_capacity(n),
        omega: Vec::with_capacity(n),
        radius: r_c.map(|_| Vec::with_capacity(n)),
        mass: m_c.map(|_| Vec::with_capacity(n)),
        angle: a_c.map(|_| Vec::with_capacity(n)),
        angmom: l_c.map(|_| Vec::with_capacity(n)),
        quat: q_c.map(|_| Vec::with_capacity(n)),
    };
    for (id, kind, v) in rows {
        out.id.push(id);
        out.kind.push(kind);
        out.pos.push(DVec2::new(v[0], v[1]));
        out.vel.push(DVec2::new(v[2], v[3]));
        out.omega.push(v[4]);
        if let Some(r) = &mut out.radius {
            r.push(v[5]);
        }
        if let Some(m) = &mut out.mass {
            m.push(v[6]);
        }
        if let Some(a) = &mut out.angle {
            a.push(v[7]);
        }
        if let Some(l) = &mut out.angmom {
            l.push(v[8]);
        }
        if let Some(q) = &mut out.quat {
            q.push([v[9], v[10], v[11], v[12]]);
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    const TWO: &str = "ITEM: TIME\n0.5\nITEM: TIMESTEP\n10\nITEM: NUMBER OF ATOMS\n2\n\
ITEM: BOX BOUNDS ff ff pp\n0 1\n0 2\n-0.1 0.1\n\
ITEM: ATOMS id type x y z vx vy vz radius omegaz mass\n\
2 1 0.5 0.6 0 1 2 0 0.01 3 0.1\n1 2 0.1 0.2 0 0 0 0 0.02 0 0.2\n\
ITEM: TIMESTEP\n5\nITEM: NUMBER OF ATOMS\n1\nITEM: BOX BOUNDS ff ff pp\n0 1\n0 2\n-0.1 0.1\n\
ITEM: ATOMS id x y\n7 0.3 0.4\n";

    fn write(name: &str, text: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("sand-dump-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("dump.txt");
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn frames_sorted_by_step_and_atoms_by_id() {
        let p = write("two", TWO);
        let idx = DumpIndex::open(std::slice::from_ref(&p)).unwrap();
        assert_eq!(idx.len(), 2);
        assert_eq!((idx.frames[0].step, idx.frames[1].step), (5, 10));
        let f = idx.frame(1).unwrap();
        assert_eq!(f.time, Some(0.5));
        assert_eq!(f.id, vec![1, 2]);
        assert_eq!(f.kind, vec![2, 1]);
        assert_eq!(f.pos[1], DVec2::new(0.5, 0.6));
        assert_eq!(f.vel[1], DVec2::new(1.0, 2.0));
        assert_eq!(f.omega[1], 3.0);
        assert_eq!(f.radius.as_deref(), Some(&[0.02, 0.01][..]));
        assert_eq!(f.mass.as_deref(), Some(&[0.2, 0.1][..]));
        let g = idx.frame(0).unwrap();
        assert_eq!((g.time, g.radius.is_none(), g.kind[0]), (None, true, 1));
    }

    #[test]
    fn a_truncated_file_says_where() {
        let cut = &TWO[..TWO.find("1 2 0.1").unwrap()];
        let p = write("cut", cut);
        let e = DumpIndex::open(&[p]).unwrap_err().to_string();
        assert!(e.contains("ends within the atoms of timestep 10"), "{e}");
    }

    #[test]
    fn a_dump_without_coordinates_is_refused() {
        let p = write("noxy", &TWO.replace("id x y", "id xs ys"));
        let e = DumpIndex::open(&[p]).unwrap_err().to_string();
        assert!(e.contains("no `x` column"), "{e}");
    }
}
