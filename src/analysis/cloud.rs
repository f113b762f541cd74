//! Particle clouds: what the analysis stage interpolates, whoever wrote the particles.
//!
//! A [`Cloud`] is one frame as structure-of-arrays: positions, velocities, volumes, an
//! optional per-particle smoothing length and any extra scalars (p, rho, k, eps…).
//! Readers: sphflume's own HDF5 snapshots, CSV with a header (including DualSPHysics'
//! PartVTK CSV) and VTK `.vtu` point data.
use super::series::{SeriesFrame, SeriesOptions};
use crate::real::{Real, Vec2};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// Errors reading particle files: always the file, the place in it and what was expected.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    /// The file could not be opened or read.
    #[error("{path}: {message}")]
    Io {
        /// File.
        path: PathBuf,
        /// OS message.
        message: String,
    },
    /// The content is not what was expected.
    #[error("{path}: {place}: expected {expected}, found {found}")]
    Format {
        /// File.
        path: PathBuf,
        /// Line, column or dataset.
        place: String,
        /// What was expected.
        expected: String,
        /// What was found.
        found: String,
    },
}

fn format_err(
    path: &Path,
    place: impl Into<String>,
    expected: impl Into<String>,
    found: impl Into<String>,
) -> ReadError {
    ReadError::Format {
        path: path.to_path_buf(),
        place: place.into(),
        expected: expected.into(),
        found: found.into(),
    }
}

/// One particle frame for the analysis stage.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Cloud {
    /// Time (s); 0 when the file carries none.
    pub time: Real,
    /// Positions (x, z) in m.
    pub pos: Vec<Vec2>,
    /// Velocities (u, w) in m/s.
    pub vel: Vec<Vec2>,
    /// Particle volumes m/ρ (or Σ² when only the spacing is known), m².
    pub vol: Vec<Real>,
    /// Per-particle smoothing length (m); `None` means the reader's uniform h.
    pub h: Option<Vec<Real>>,
    /// Extra per-particle scalars by name (p, rho, k, eps, …).
    pub scalars: Vec<(String, Vec<Real>)>,
}

impl Cloud {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.pos.len()
    }
    /// True without particles.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }
    /// A named scalar.
    pub fn scalar(&self, name: &str) -> Option<&[Real]> {
        self.scalars
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
    }

    /// Check every value is finite and every volume and h positive; names the first culprit.
    pub fn validate(&self, path: &Path) -> Result<(), ReadError> {
        let n = self.len();
        if n == 0 {
            return Err(format_err(
                path,
                "particles",
                "at least one particle",
                "none",
            ));
        }
        let bad = |what: &str, i: usize, v: Real, expect: &str| {
            format_err(path, format!("particle {i}, {what}"), expect, v.to_string())
        };
        for i in 0..n {
            for (k, name) in ["x", "z"].iter().enumerate() {
                if !self.pos[i][k].is_finite() {
                    return Err(bad(name, i, self.pos[i][k], "a finite number"));
                }
            }
            for (k, name) in ["u", "w"].iter().enumerate() {
                if !self.vel[i][k].is_finite() {
                    return Err(bad(name, i, self.vel[i][k], "a finite number"));
                }
            }
            if !(self.vol[i] > 0.0 && self.vol[i].is_finite()) {
                return Err(bad(
                    "volume (mass/rho)",
                    i,
                    self.vol[i],
                    "a finite value > 0",
                ));
            }
            if let Some(h) = &self.h {
                if !(h[i] > 0.0 && h[i].is_finite()) {
                    return Err(bad("h", i, h[i], "a finite value > 0"));
                }
            }
        }
        Ok(())
    }

    /// A cloud from a sphflume snapshot frame (volume m/ρ, scalars p and rho).
    pub fn from_frame(f: &crate::snapshot::Frame) -> Self {
        let n = f.x.len();
        Self {
            time: f.time,
            pos: (0..n).map(|i| [f.x[i], f.z[i]]).collect(),
            vel: (0..n).map(|i| [f.u[i], f.w[i]]).collect(),
            vol: (0..n).map(|i| f.mass[i] / f.rho[i]).collect(),
            h: None,
            scalars: [
                ("p", &f.p),
                ("rho", &f.rho),
                ("k", &f.k),
                ("eps", &f.eps),
                ("nut", &f.nut),
            ]
            .into_iter()
            .filter(|(_, v)| !v.is_empty())
            .map(|(n, v)| (n.to_string(), v.clone()))
            .collect(),
        }
    }

    /// A cloud of a running simulation, built exactly as [`Cloud::from_frame`] builds it from
    /// the stored frame, so online and offline analysis see the same numbers.
    pub fn from_sim(sim: &crate::solver::Simulation) -> Self {
        Self::from_frame(&crate::snapshot::Frame::from_sim(sim))
    }
}

pub use crate::scene::analysis::ColumnMap;

/// Names recognised without a mapping (compared case-insensitively, units in `[…]` dropped).
/// DualSPHysics' PartVTK CSV writes `Pos.x;Pos.y;Pos.z;…;Vel.x;Vel.z;Rhop;Mass;Press`.
const NAMES: [(&str, &[&str]); 7] = [
    ("x", &["x", "pos.x", "pos_x", "points:0"]),
    ("z", &["z", "pos.z", "pos_z", "points:1", "y"]),
    ("u", &["u", "vx", "vel.x", "vel_x", "velocity:0"]),
    ("w", &["w", "vz", "vel.z", "vel_z", "velocity:1", "v"]),
    ("mass", &["mass", "m"]),
    ("rho", &["rho", "rhop", "density"]),
    ("h", &["h", "smoothing_length"]),
];
/// Extra scalars kept when present.
const SCALARS: [(&str, &[&str]); 4] = [
    ("p", &["p", "press", "pressure"]),
    ("k", &["k", "tke"]),
    ("eps", &["eps", "epsilon"]),
    ("rho", &["rho", "rhop", "density"]),
];

fn clean(name: &str) -> String {
    let n = name.split('[').next().unwrap_or("").trim();
    n.to_ascii_lowercase()
}

/// How a reader turns mass/density (or their absence) into volumes.
#[derive(Debug, Clone, Copy, Default)]
pub struct VolumeRule {
    /// Particle spacing Σ (m): volume Σ² where mass or density is missing.
    pub spacing: Option<Real>,
}

fn volumes(
    path: &Path,
    mass: Option<&[Real]>,
    rho: Option<&[Real]>,
    n: usize,
    rule: VolumeRule,
) -> Result<Vec<Real>, ReadError> {
    match (mass, rho, rule.spacing) {
        (Some(m), Some(r), _) => Ok(m.iter().zip(r).map(|(m, r)| m / r).collect()),
        (_, _, Some(dx)) if dx > 0.0 && dx.is_finite() => Ok(vec![dx * dx; n]),
        (_, _, Some(dx)) => Err(format_err(
            path,
            "--spacing",
            "a finite value > 0 (m)",
            dx.to_string(),
        )),
        _ => Err(format_err(
            path,
            "columns",
            "mass and rho columns, or --spacing to give every particle the volume Σ²",
            format!(
                "{}{}",
                if mass.is_none() { "no mass " } else { "" },
                if rho.is_none() { "no rho" } else { "" }
            ),
        )),
    }
}

/// The head DualSPHysics' PartVTK writes above the columns of a CSV part,
/// `TimeStep [s];Np;…` and the values below it: (the part's time, the lines it takes).
fn dualsphysics_head(text: &str) -> Option<(Real, usize)> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, head) = lines.next()?;
    if !head
        .trim_start()
        .to_ascii_lowercase()
        .starts_with("timestep")
    {
        return None;
    }
    let (k, values) = lines.next()?;
    let sep = if values.contains(';') { ';' } else { ',' };
    let t = values.split(sep).next()?.trim().parse::<Real>().ok()?;
    Some((t, k + 1))
}

/// Read a CSV particle file: a header line, then one particle per line; `,` or `;` (taken
/// from the header), lines starting with `#` skipped. A DualSPHysics PartVTK head above the
/// header gives the frame its time.
pub fn read_csv(path: &Path, map: &ColumnMap, rule: VolumeRule) -> Result<Cloud, ReadError> {
    read_csv_timed(path, map, rule).map(|(c, _)| c)
}

/// [`read_csv`], and whether the file carried its time (a PartVTK head).
pub fn read_csv_timed(
    path: &Path,
    map: &ColumnMap,
    rule: VolumeRule,
) -> Result<(Cloud, bool), ReadError> {
    let whole = std::fs::read_to_string(path).map_err(|e| ReadError::Io {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    // A UTF-8 byte-order mark is not part of the first line.
    let whole = whole.strip_prefix('\u{feff}').unwrap_or(&whole);
    let head = dualsphysics_head(whole);
    let (time, skipped) = head.unwrap_or((0.0, 0));
    // Byte offset and line number (0-based) of the header line: the first line after the
    // PartVTK head that is neither blank nor a comment.
    let mut offset = 0usize;
    let mut header_at = None;
    for (k, line) in whole.split_inclusive('\n').enumerate() {
        let l = line.trim();
        if k >= skipped && !l.is_empty() && !l.starts_with('#') {
            header_at = Some((offset, k));
            break;
        }
        offset += line.len();
    }
    let (header_start, header_line) = header_at.ok_or_else(|| {
        format_err(
            path,
            "line 1",
            "a header line (x, z, u, w, …)",
            "an empty file",
        )
    })?;
    let rest = &whole[header_start..];
    let header_len = rest.find('\n').map_or(rest.len(), |e| e + 1);
    let header = &rest[..header_len];
    let delim = if header.contains(';') { b';' } else { b',' };
    let mut rdr = csv::ReaderBuilder::new()
        .delimiter(delim)
        .trim(csv::Trim::All)
        .from_reader(header.as_bytes());
    let headers: Vec<String> = rdr
        .headers()
        .map_err(|e| format_err(path, "header", "a header line", e.to_string()))?
        .iter()
        .map(clean)
        .collect();
    let find = |explicit: &Option<String>, names: &[&str]| -> Option<usize> {
        match explicit {
            Some(c) => headers.iter().position(|h| *h == clean(c)),
            None => names
                .iter()
                .find_map(|n| headers.iter().position(|h| h == n)),
        }
    };
    let explicit = |key: &str| -> Option<String> {
        match key {
            "x" => map.x.clone(),
            "z" => map.z.clone(),
            "u" => map.u.clone(),
            "w" => map.w.clone(),
            "mass" => map.mass.clone(),
            "rho" => map.rho.clone(),
            _ => map.h.clone(),
        }
    };
    let mut cols: Vec<Option<usize>> = Vec::new();
    for (key, names) in NAMES {
        let e = explicit(key);
        let c = find(&e, names);
        if c.is_none() && (e.is_some() || ["x", "z", "u", "w"].contains(&key)) {
            return Err(format_err(
                path,
                "header",
                format!(
                    "a column for {key} ({})",
                    e.map(|c| format!("'{c}' as mapped"))
                        .unwrap_or_else(|| format!(
                            "one of {}, or map it with --columns {key}=NAME",
                            names.join(", ")
                        ))
                ),
                format!("columns {}", headers.join(", ")),
            ));
        }
        cols.push(c);
    }
    let scalar_cols: Vec<(&str, usize)> = SCALARS
        .iter()
        .filter_map(|(k, names)| {
            names
                .iter()
                .find_map(|n| headers.iter().position(|h| h == n))
                .map(|c| (*k, c))
        })
        .collect();
    let wanted: Vec<usize> = cols
        .iter()
        .flatten()
        .copied()
        .chain(scalar_cols.iter().map(|(_, c)| *c))
        .collect();
    let body = &rest[header_len..];
    let first_line = header_line + 2;
    let mut parsed = parse_columns(body, delim, headers.len(), &wanted)
        .map_err(|e| e.into_read_error(path, body, first_line, &headers))?
        .into_iter();
    let mut data: Vec<Vec<Real>> = cols
        .iter()
        .map(|c| match c {
            Some(_) => parsed.next().unwrap_or_default(),
            None => Vec::new(),
        })
        .collect();
    let sdata: Vec<Vec<Real>> = parsed.collect();
    data.resize(NAMES.len(), Vec::new());
    let n = data[0].len();
    let get = |k: usize| cols[k].map(|_| data[k].as_slice());
    let vol = volumes(path, get(4), get(5), n, rule)?;
    let cloud = Cloud {
        time,
        pos: (0..n).map(|i| [data[0][i], data[1][i]]).collect(),
        vel: (0..n).map(|i| [data[2][i], data[3][i]]).collect(),
        vol,
        h: get(6).map(|h| h.to_vec()),
        scalars: scalar_cols
            .iter()
            .zip(sdata)
            .map(|((k, _), v)| (k.to_string(), v))
            .collect(),
    };
    cloud.validate(path)?;
    Ok((cloud, head.is_some()))
}

/// Where the data lines of a CSV file went wrong: the byte offset of the line in the body and
/// what was wrong with it.
#[derive(Debug)]
struct LineError {
    at: usize,
    kind: LineErrorKind,
}

#[derive(Debug)]
enum LineErrorKind {
    Fields(usize),
    Number { column: usize, text: String },
}

impl LineError {
    /// The error in the reader's terms: the line counted from the file's start.
    fn into_read_error(
        self,
        path: &Path,
        body: &str,
        first_line: usize,
        headers: &[String],
    ) -> ReadError {
        let line = first_line
            + body.as_bytes()[..self.at]
                .iter()
                .filter(|&&b| b == b'\n')
                .count();
        match self.kind {
            LineErrorKind::Fields(found) => format_err(
                path,
                format!("line {line}"),
                format!("{} fields", headers.len()),
                format!("{found} fields"),
            ),
            LineErrorKind::Number { column, text } => format_err(
                path,
                format!("line {line}, column '{}'", headers[column]),
                "a number",
                format!("'{text}'"),
            ),
        }
    }
}

/// Data lines per parallel piece: large enough that a piece's start-up costs nothing.
const CSV_PIECE_BYTES: usize = 1 << 20;

/// The numbers of columns `wanted` of every data line of `body`, one vector per wanted
/// column, in line order. A line has `width` fields split at `delim`, each trimmed of
/// whitespace and of one pair of surrounding quotes; blank lines and lines starting with `#`
/// are skipped. Pieces of about a megabyte, cut at line ends, are parsed in parallel and
/// joined in order, so the result does not depend on the thread count.
fn parse_columns(
    body: &str,
    delim: u8,
    width: usize,
    wanted: &[usize],
) -> Result<Vec<Vec<Real>>, LineError> {
    let bytes = body.as_bytes();
    let mut cuts = vec![0usize];
    while *cuts.last().unwrap_or(&0) < bytes.len() {
        let from = cuts[cuts.len() - 1] + CSV_PIECE_BYTES;
        let cut = if from >= bytes.len() {
            bytes.len()
        } else {
            bytes[from..]
                .iter()
                .position(|&b| b == b'\n')
                .map_or(bytes.len(), |p| from + p + 1)
        };
        cuts.push(cut);
    }
    let pieces: Vec<Result<Vec<Vec<Real>>, LineError>> = cuts
        .par_windows(2)
        .map(|c| parse_piece(&body[c[0]..c[1]], c[0], delim, width, wanted))
        .collect();
    let pieces = pieces.into_iter().collect::<Result<Vec<_>, _>>()?;
    let rows: usize = pieces.iter().map(|p| p.first().map_or(0, Vec::len)).sum();
    let out: Vec<Vec<Real>> = (0..wanted.len())
        .into_par_iter()
        .map(|k| {
            let mut o = Vec::with_capacity(rows);
            for p in &pieces {
                o.extend_from_slice(&p[k]);
            }
            o
        })
        .collect();
    Ok(out)
}

/// [`parse_columns`] of one piece starting at byte `base` of the body.
fn parse_piece(
    piece: &str,
    base: usize,
    delim: u8,
    width: usize,
    wanted: &[usize],
) -> Result<Vec<Vec<Real>>, LineError> {
    let estimate = piece.len() / (width * 8).max(1);
    let mut out: Vec<Vec<Real>> = (0..wanted.len())
        .map(|_| Vec::with_capacity(estimate))
        .collect();
    // Which wanted slots each file column feeds (a column may feed two, e.g. rho).
    let mut feeds: Vec<Vec<usize>> = vec![Vec::new(); width];
    for (slot, &c) in wanted.iter().enumerate() {
        feeds[c].push(slot);
    }
    let mut at = base;
    for line in piece.as_bytes().split_inclusive(|&b| b == b'\n') {
        let start = at;
        at += line.len();
        let l = line.trim_ascii();
        if l.is_empty() || l[0] == b'#' {
            continue;
        }
        let mut n = 0usize;
        for (c, field) in l.split(|&b| b == delim).enumerate() {
            n += 1;
            if c >= width || feeds[c].is_empty() {
                continue;
            }
            let f = field.trim_ascii();
            let f = f
                .strip_prefix(b"\"")
                .and_then(|f| f.strip_suffix(b"\""))
                .unwrap_or(f);
            // fast-float2: the shortest-path parse of Lemire's algorithm, the same values
            // as `str::parse` at about twice its speed on long mantissas.
            let v: Real = fast_float2::parse(f).map_err(|_| LineError {
                at: start,
                kind: LineErrorKind::Number {
                    column: c,
                    text: String::from_utf8_lossy(f).into_owned(),
                },
            })?;
            for &slot in &feeds[c] {
                out[slot].push(v);
            }
        }
        if n != width {
            return Err(LineError {
                at: start,
                kind: LineErrorKind::Fields(n),
            });
        }
    }
    Ok(out)
}

/// The block headers of a zlib-compressed `.vtu`'s inline binary arrays, checked before
/// vtkio reads them: vtkio 0.7.0-rc2 allocates the uncompressed size the header declares
/// before it decompresses, so a damaged header would abort the process (found by
/// tests/integration/fuzz.rs). A header must declare at least one block, compressed sizes
/// that the array's data hold, and an uncompressed size zlib can reach from them (at most
/// 1032:1, zlib's largest ratio, plus a block's overhead).
#[cfg(feature = "vtk")]
fn check_compressed_headers(path: &Path) -> Result<(), ReadError> {
    use base64::Engine as _;
    let Ok(text) = std::fs::read_to_string(path) else {
        return Ok(()); // vtkio reports what it cannot read
    };
    let head = String::from_utf8_lossy(&text.as_bytes()[..text.len().min(1000)]);
    if !head.contains("compressor=") {
        return Ok(());
    }
    let bad = |why: &str| {
        format_err(
            path,
            "DataArray",
            "a zlib block header that matches its data",
            why,
        )
    };
    if !head.contains("vtkZLibDataCompressor") {
        return Err(format_err(
            path,
            "compressor",
            "vtkZLibDataCompressor or none",
            "another compressor",
        ));
    }
    let wide = head.contains(r#"header_type="UInt64""#);
    let big = head.contains(r#"byte_order="BigEndian""#);
    let hs = if wide { 8 } else { 4 };
    let b64 = |n: usize| n.div_ceil(3) * 4;
    let num = |b: &[u8]| -> u64 {
        let mut a = [0u8; 8];
        if big {
            a[8 - hs..].copy_from_slice(&b[..hs]);
            u64::from_be_bytes(a)
        } else {
            a[..hs].copy_from_slice(&b[..hs]);
            u64::from_le_bytes(a)
        }
    };
    let engine = base64::engine::general_purpose::STANDARD;
    let mut rest = text.as_str();
    while let Some(i) = rest.find("<DataArray") {
        rest = &rest[i + 10..];
        let Some(close) = rest.find('>') else { break };
        let (tag, body) = (&rest[..close], &rest[close + 1..]);
        if !tag.contains(r#"format="binary""#) || tag.ends_with('/') {
            continue;
        }
        let data = body[..body.find('<').unwrap_or(body.len())].trim();
        // The first `n` bytes of the array's base64 (the header is encoded on its own).
        let prefix = |n: usize, short: &str| {
            let s = data.get(..b64(n)).ok_or_else(|| bad(short))?;
            engine
                .decode(s)
                .map_err(|_| bad("a header that is not base64"))
        };
        let nb = num(&prefix(hs, "a header shorter than its first number")?) as usize;
        if nb == 0 || nb > data.len() {
            return Err(bad(&format!("{nb} blocks")));
        }
        let hlen = hs * (3 + nb);
        let hdr = prefix(hlen, "a header longer than its array")?;
        if hdr.len() < hlen {
            return Err(bad("a truncated header"));
        }
        let (nu, np) = (num(&hdr[hs..]), num(&hdr[2 * hs..]));
        let nc: u64 = (0..nb)
            .map(|k| num(&hdr[(3 + k) * hs..]))
            .fold(0, u64::saturating_add);
        let held = ((data.len() - b64(hlen)) as u64 / 4) * 3;
        let total = nu
            .checked_mul(nb as u64 - 1)
            .and_then(|t| t.checked_add(np));
        let reachable = nc.saturating_mul(1032).saturating_add(64 * nb as u64);
        if nc > held || np > nu || total.is_none_or(|t| t > reachable) {
            return Err(bad(&format!(
                "{nb} blocks of {nu} bytes ({np} in the last) from {nc} compressed bytes, {held} held"
            )));
        }
    }
    Ok(())
}

/// Read a `.vtu` (VTK XML unstructured grid) with point data: points give x and z (the
/// vertical is the second coordinate, as sphflume writes it, or the third when the second
/// is constant, as 3-D codes write a 2-D x–z run); a 3-component `velocity`/`Vel` array.
#[cfg(feature = "vtk")]
pub fn read_vtu(path: &Path, rule: VolumeRule) -> Result<Cloud, ReadError> {
    use vtkio::model::{Attribute, DataSet, Piece};
    check_compressed_headers(path)?;
    // vtkio 0.7.0-rc2 panics on some damaged base64 data (found by tests/integration/fuzz.rs):
    // a panic in the parser is a damaged file, not a crash.
    let vtk = std::panic::catch_unwind(|| vtkio::Vtk::import(path))
        .map_err(|_| {
            format_err(
                path,
                "file",
                "a VTK XML .vtu file",
                "data the VTK parser cannot decode (damaged binary block)",
            )
        })?
        .map_err(|e| format_err(path, "file", "a VTK XML .vtu file", e.to_string()))?;
    let piece = match vtk.data {
        DataSet::UnstructuredGrid { pieces, .. } => pieces
            .into_iter()
            .next()
            .ok_or_else(|| format_err(path, "UnstructuredGrid", "one piece", "none"))?,
        other => {
            return Err(format_err(
                path,
                "dataset",
                "UnstructuredGrid",
                format!("{:?}", std::mem::discriminant(&other)),
            ))
        }
    };
    let piece = match piece {
        Piece::Inline(p) => *p,
        _ => {
            return Err(format_err(
                path,
                "Piece",
                "inline data",
                "an external piece reference",
            ))
        }
    };
    let pts: Vec<f64> = piece
        .points
        .cast_into::<f64>()
        .ok_or_else(|| format_err(path, "Points", "numeric coordinates", "another type"))?;
    if !pts.len().is_multiple_of(3) {
        return Err(format_err(
            path,
            "Points",
            "3 components per point",
            format!("{} values", pts.len()),
        ));
    }
    let n = pts.len() / 3;
    let y_const = (0..n).all(|i| pts[3 * i + 1] == pts[1]);
    let zc = if y_const && n > 1 { 2 } else { 1 };
    let mut arrays: Vec<(String, usize, Vec<f64>)> = Vec::new();
    for a in piece.data.point {
        if let Attribute::DataArray(d) = a {
            let nc = d.elem.num_comp() as usize;
            let v = d.data.cast_into::<f64>().ok_or_else(|| {
                format_err(
                    path,
                    format!("PointData '{}'", d.name),
                    "numeric data",
                    "another type",
                )
            })?;
            if v.len() != n * nc {
                return Err(format_err(
                    path,
                    format!("PointData '{}'", d.name),
                    format!("{} values ({n} points × {nc})", n * nc),
                    format!("{} values", v.len()),
                ));
            }
            arrays.push((clean(&d.name), nc, v));
        } else if let Attribute::Field { name, data_array } = a {
            // vtkio files an array whose length does not fit the points as a field array.
            let found = data_array
                .iter()
                .map(|f| format!("{} values", f.data.len()))
                .collect::<Vec<_>>()
                .join(", ");
            return Err(format_err(
                path,
                format!("PointData '{name}'"),
                format!("{n} values per component (one per point)"),
                found,
            ));
        }
    }
    // vtkio drops an array whose length does not fit the points without a word: compare
    // with the arrays the file declares.
    for name in declared_point_arrays(path) {
        if !arrays.iter().any(|(a, _, _)| *a == clean(&name)) {
            return Err(format_err(
                path,
                format!("PointData '{name}'"),
                format!("{n} values per component (one per point)"),
                "another number of values",
            ));
        }
    }
    let vel = arrays
        .iter()
        .find(|(name, nc, _)| ["velocity", "vel", "v"].contains(&name.as_str()) && *nc >= 2)
        .ok_or_else(|| {
            format_err(
                path,
                "PointData",
                "a velocity array (velocity or Vel, 3 components)",
                "none",
            )
        })?;
    let nc = vel.1;
    let vz = if zc == 2 && nc == 3 { 2 } else { 1 };
    let scalar = |names: &[&str]| {
        arrays
            .iter()
            .find(|(name, c, _)| *c == 1 && names.contains(&name.as_str()))
            .map(|(_, _, v)| v.clone())
    };
    let mass = scalar(&["mass"]);
    let rho = scalar(&["rho", "rhop", "density"]);
    let vol = volumes(path, mass.as_deref(), rho.as_deref(), n, rule)?;
    let mut scalars = Vec::new();
    for (k, names) in SCALARS {
        if let Some(v) = scalar(names) {
            scalars.push((k.to_string(), v));
        }
    }
    let cloud = Cloud {
        time: 0.0,
        pos: (0..n).map(|i| [pts[3 * i], pts[3 * i + zc]]).collect(),
        vel: (0..n)
            .map(|i| [vel.2[nc * i], vel.2[nc * i + vz]])
            .collect(),
        vol,
        h: scalar(&["h", "smoothing_length"]),
        scalars,
    };
    cloud.validate(path)?;
    Ok(cloud)
}

/// Where frames come from: a sphflume HDF5 file (many frames), one CSV/VTU frame, or a
/// series of another code's frames (see [`super::series`]).
pub enum Source {
    /// sphflume `particles.h5`.
    #[cfg(feature = "hdf5")]
    Hdf5(crate::snapshot::Hdf5Reader),
    /// One frame already read.
    Single(Box<Cloud>),
    /// Frames read one at a time from their files.
    Series {
        /// The frames.
        frames: Vec<SeriesFrame>,
        /// CSV columns.
        map: ColumnMap,
        /// Volumes.
        rule: VolumeRule,
        /// Times and arrays.
        opts: SeriesOptions,
    },
}

impl Source {
    /// Open by extension: `.h5`/`.hdf5` (sphflume's or a PySPH file), `.csv`/`.txt`, `.vtu`,
    /// a `.pvd` collection, or a pattern with one `*` in the file name.
    pub fn open(path: &Path, map: &ColumnMap, rule: VolumeRule) -> Result<Self, ReadError> {
        Self::open_with(path, map, rule, &SeriesOptions::default())
    }

    /// [`Source::open`] with the times and array of a series.
    pub fn open_with(
        path: &Path,
        map: &ColumnMap,
        rule: VolumeRule,
        opts: &SeriesOptions,
    ) -> Result<Self, ReadError> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase())
            .unwrap_or_default();
        let series = |frames| Source::Series {
            frames,
            map: map.clone(),
            rule,
            opts: opts.clone(),
        };
        if path
            .file_name()
            .is_some_and(|n| n.to_string_lossy().contains('*'))
        {
            return Ok(series(super::series::pattern_frames(path, opts)?));
        }
        if !path.exists() {
            return Err(ReadError::Io {
                path: path.to_path_buf(),
                message: "no such file".into(),
            });
        }
        match ext.as_str() {
            "pvd" => Ok(series(super::series::pvd_frames(path)?)),
            #[cfg(feature = "hdf5")]
            "h5" | "hdf5" if super::series::is_pysph(path) => Ok(series(vec![SeriesFrame {
                path: path.to_path_buf(),
                time: None,
                fallback: false,
            }])),
            #[cfg(feature = "hdf5")]
            "h5" | "hdf5" => crate::snapshot::Hdf5Reader::open(path)
                .map(Source::Hdf5)
                .map_err(|e| format_err(path, "file", "a sphflume particles.h5", e.to_string())),
            "csv" | "txt" => Ok(Source::Single(Box::new(read_csv(path, map, rule)?))),
            #[cfg(feature = "vtk")]
            "vtu" => Ok(Source::Single(Box::new(read_vtu(path, rule)?))),
            _ => Err(format_err(
                path,
                "extension",
                ".h5, .hdf5, .csv, .vtu, .pvd or a pattern with *",
                format!("'.{ext}'"),
            )),
        }
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        match self {
            #[cfg(feature = "hdf5")]
            Source::Hdf5(r) => r.len(),
            Source::Single(_) => 1,
            Source::Series { frames, .. } => frames.len(),
        }
    }
    /// True without frames.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// [`Self::frame`], moving a single-frame file's cloud out instead of copying it (a
    /// later call for it reads an empty cloud).
    pub fn take_frame(&mut self, k: usize, path: &Path) -> Result<Cloud, ReadError> {
        match self {
            Source::Single(c) if k == 0 => Ok(std::mem::take(&mut **c)),
            _ => self.frame(k, path),
        }
    }

    /// Frame `k`.
    pub fn frame(&self, k: usize, path: &Path) -> Result<Cloud, ReadError> {
        match self {
            #[cfg(feature = "hdf5")]
            Source::Hdf5(r) => {
                let f = r.read(k).map_err(|e| {
                    format_err(
                        path,
                        format!("frame {k}"),
                        "a readable frame",
                        e.to_string(),
                    )
                })?;
                let c = Cloud::from_frame(&f);
                c.validate(path)?;
                Ok(c)
            }
            Source::Series {
                frames,
                map,
                rule,
                opts,
            } => {
                let f = frames.get(k).ok_or_else(|| {
                    format_err(
                        path,
                        format!("frame {k}"),
                        format!("frame 0..{}", frames.len()),
                        "a later frame",
                    )
                })?;
                super::series::read_frame(f, map, *rule, opts)
            }
            Source::Single(c) => {
                if k == 0 {
                    Ok((**c).clone())
                } else {
                    Err(format_err(
                        path,
                        format!("frame {k}"),
                        "frame 0 (single-frame file)",
                        "a later frame",
                    ))
                }
            }
        }
    }
}

/// `Name="…"` of every DataArray in the first `<PointData>` block of a VTK XML file (the
/// header is text in every VTK XML encoding, ascii, base64 or appended).
#[cfg(feature = "vtk")]
fn declared_point_arrays(path: &Path) -> Vec<String> {
    let Ok(bytes) = std::fs::read(path) else {
        return Vec::new();
    };
    let find = |hay: &[u8], needle: &[u8]| hay.windows(needle.len()).position(|w| w == needle);
    let Some(a) = find(&bytes, b"<PointData") else {
        return Vec::new();
    };
    let end = find(&bytes[a..], b"</PointData>").map_or(bytes.len(), |e| a + e);
    let block = String::from_utf8_lossy(&bytes[a..end]);
    block
        .split("<DataArray")
        .skip(1)
        .filter_map(|tag| {
            let tag = tag.split('>').next()?;
            let rest = tag.split("Name=\"").nth(1)?;
            Some(rest.split('"').next()?.to_string())
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The parallel parser reads what the standard library reads, line for line: comments,
    /// blank lines, CRLF ends, padded and quoted fields; a body several pieces long joins
    /// its pieces in order; an error names the line counted from the file's start.
    #[test]
    fn test_parse_columns_reads_what_str_parse_reads() {
        let small = "# a comment\n1.5, -2e-3 ,\"7\"\r\n\n  3,4.25,-0\n";
        let cols = parse_columns(small, b',', 3, &[2, 0, 0]).unwrap();
        assert_eq!(cols, vec![vec![7.0, -0.0], vec![1.5, 3.0], vec![1.5, 3.0]]);
        assert!(cols[0][1].is_sign_negative(), "-0 keeps its sign");

        // About 4.7 MB: five pieces. Values with 17 significant digits, as the solver writes.
        let rows = 100_000;
        let value =
            |i: usize, c: usize| (i as f64 * 0.618_033_988_749_894_9 + c as f64).sin() * 1e3;
        let mut body = String::new();
        for i in 0..rows {
            body += &format!("{:.16e};{:.16e};{}\n", value(i, 0), value(i, 1), i);
        }
        assert!(body.len() > 3 * CSV_PIECE_BYTES);
        let cols = parse_columns(&body, b';', 3, &[1, 2]).unwrap();
        assert_eq!(cols[0].len(), rows);
        for (i, line) in body.lines().enumerate() {
            let want: Vec<f64> = line.split(';').map(|s| s.parse().unwrap()).collect();
            assert_eq!(cols[0][i].to_bits(), want[1].to_bits(), "line {i}");
            assert_eq!(cols[1][i], i as f64);
        }

        // A bad number on data line 80,001 (body line 80,000, 0-based) of a file whose body
        // starts on line 2: the error is at line 80,002, in the fourth piece.
        let error_of = |bad: &str| {
            parse_columns(bad, b';', 3, &[1])
                .unwrap_err()
                .into_read_error(
                    Path::new("f.csv"),
                    bad,
                    2,
                    &["a".into(), "b".into(), "c".into()],
                )
        };
        let mut lines: Vec<&str> = body.lines().collect();
        lines[80_000] = "1;x1;3";
        let bad = lines.join("\n");
        let e = error_of(&bad);
        let msg = e.to_string();
        assert!(
            msg.contains("line 80002, column 'b'") && msg.contains("'x1'"),
            "{msg}"
        );
        // A short line: its field count.
        lines[80_000] = "1;2";
        let bad = lines.join("\n");
        let e = error_of(&bad);
        assert!(
            e.to_string().contains("line 80002") && e.to_string().contains("2 fields"),
            "{e}"
        );
    }
}
