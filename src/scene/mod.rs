//! Scenes: TOML files under `pipelines/` → validated [`Scene`] → [`Resolved`] (derived h,
//! particle mass, Δt bounds), which is logged and written beside every output. The scene's
//! walls as geometry ([`walls`]), their prescribed motion ([`motion`]) and the paddle's wave
//! theory ([`wavemaker`]) live here too, so that validating a scene needs nothing downstream;
//! the ghosts built on them are [`crate::boundary`]'s.

pub mod analysis;
pub mod geometry;
pub mod initial;
pub mod motion;
pub mod resolve;
pub mod schema;
pub mod validate;
pub mod walls;
pub mod wavemaker;

pub use schema::*;
pub use validate::Problem;

use crate::real::Real;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Gravity assumed by the piston law (m/s²); `fluid.gravity` must have this magnitude.
pub const PISTON_G: Real = 9.81;

/// The scene the binary runs when no file is given (`sphflume run`).
pub const DEFAULT_SCENE: &str = include_str!("../../pipelines/quickstart.toml");
/// Name shown for the embedded default scene in messages.
pub const DEFAULT_SCENE_NAME: &str = "<embedded pipelines/quickstart.toml>";

/// Errors while loading a scene.
#[non_exhaustive]
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The file could not be read.
    #[error("cannot read scene file {path}: {source}")]
    Io {
        /// File.
        path: PathBuf,
        /// Cause.
        source: std::io::Error,
    },
    /// TOML syntax error, unknown key or wrong type.
    #[error("{path}: {message}")]
    Parse {
        /// File.
        path: String,
        /// The parser's message (names the key and, without --set, the line).
        message: String,
    },
    /// A `--set key=value` could not be applied.
    #[error("--set {assignment}: {message}")]
    BadSet {
        /// The assignment as given.
        assignment: String,
        /// What is wrong.
        message: String,
    },
    /// One or more values out of range; all are listed.
    #[error("{path}: {} problem(s):\n{}", problems.len(), problems.iter().map(|p| format!("  - {p}")).collect::<Vec<_>>().join("\n"))]
    Invalid {
        /// File.
        path: String,
        /// Every problem found.
        problems: Vec<Problem>,
    },
}

/// Derived quantities, fixed at start.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Derived {
    /// Smoothing length h = hdx·Σ (m).
    pub h: Real,
    /// Kernel support radius 2h (m).
    pub support_radius: Real,
    /// Mass of a particle at ρ0 (kg per m of width): ρ0 Σ².
    pub particle_mass: Real,
    /// Number of fluid particles.
    pub n_fluid: usize,
    /// Acoustic bound C h / c at rest (s).
    pub dt_acoustic: Real,
    /// Viscous bound C_ν h²/ν (s); infinite without laminar viscosity.
    pub dt_viscous: Real,
    /// Force bound C_f √(h/g) at rest (s).
    pub dt_force: Real,
    /// Expected Mach number: expected velocity / c.
    pub expected_mach: Real,
    /// Hydrostatic reference level used by pressure smoothing (m).
    pub reference_level: Real,
}

/// A scene with its derived quantities: what `resolved.toml` holds.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Resolved {
    /// Where it came from.
    pub source: String,
    /// The scene after `--set` overrides.
    pub scene: Scene,
    /// Derived values.
    pub derived: Derived,
}

impl Resolved {
    /// TOML text of the resolved scene (written to `resolved.toml` and into outputs).
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self)
            .unwrap_or_else(|e| format!("# resolved scene not serialisable: {e}"))
    }
}

/// Read a scene file (or the embedded default when `path` is `None`), apply `--set`
/// overrides, validate and resolve.
pub fn load(path: Option<&Path>, sets: &[String]) -> Result<Resolved, SceneError> {
    let (name, text) = match path {
        Some(p) => (
            p.display().to_string(),
            std::fs::read_to_string(p).map_err(|source| SceneError::Io {
                path: p.to_path_buf(),
                source,
            })?,
        ),
        None => (DEFAULT_SCENE_NAME.to_string(), DEFAULT_SCENE.to_string()),
    };
    from_str(&name, &text, sets)
}

/// Scenes the binary carries, by file name: what an embedded scene's `extends` can name.
const EMBEDDED: &[(&str, &str)] = &[(
    "plunging_breaker.toml",
    include_str!("../../pipelines/plunging_breaker.toml"),
)];

/// The scene a top-level `extends = "FILE"` names, merged under `table`: FILE is read beside
/// the scene file `name` (or, for a scene without a file, among [`EMBEDDED`]), its own
/// `extends` followed, and every table of `table` merged key by key over it; any other value,
/// an array of tables (`[[walls]]`) among them, replaces the base's whole.
fn extend(name: &str, mut table: toml::Table, depth: usize) -> Result<toml::Table, SceneError> {
    let Some(base) = table.remove("extends") else {
        return Ok(table);
    };
    let bad = |message: String| SceneError::Parse {
        path: name.to_string(),
        message,
    };
    let toml::Value::String(file) = base else {
        return Err(bad(format!(
            "extends = {base}: allowed the file name of a scene, as a string"
        )));
    };
    if depth >= 8 {
        return Err(bad(format!(
            "extends = \"{file}\": allowed a chain of at most 8 scenes (a scene extends itself?)"
        )));
    }
    let (base_name, text) = if Path::new(name).is_file() {
        let p = Path::new(name)
            .parent()
            .unwrap_or(Path::new("."))
            .join(&file);
        let text = std::fs::read_to_string(&p).map_err(|e| {
            bad(format!(
                "extends = \"{file}\": cannot read {}: {e} (a path relative to this scene's folder)",
                p.display()
            ))
        })?;
        (p.display().to_string(), text)
    } else {
        let key = Path::new(&file).file_name().and_then(|f| f.to_str());
        let Some((f, t)) = EMBEDDED.iter().find(|(f, _)| Some(*f) == key) else {
            let carried: Vec<_> = EMBEDDED.iter().map(|e| e.0).collect();
            return Err(bad(format!(
                "extends = \"{file}\": a scene without a file extends one the binary carries ({})",
                carried.join(", ")
            )));
        };
        (format!("<embedded pipelines/{f}>"), t.to_string())
    };
    let parsed: toml::Table = toml::from_str(&text).map_err(|e| SceneError::Parse {
        path: base_name.clone(),
        message: describe(&text, &e),
    })?;
    let mut merged = extend(&base_name, parsed, depth + 1)?;
    merge(&mut merged, table);
    Ok(merged)
}

/// `over` merged into `base`: tables key by key, any other value replacing the base's.
fn merge(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

/// Parse, override, validate and resolve scene text; `name` is used in messages.
pub fn from_str(name: &str, text: &str, sets: &[String]) -> Result<Resolved, SceneError> {
    let parse_err = |message: String| SceneError::Parse {
        path: name.to_string(),
        message,
    };
    let table: toml::Table = toml::from_str(text).map_err(|e| parse_err(describe(text, &e)))?;
    let extends = table.contains_key("extends");
    let scene: Scene = if sets.is_empty() && !extends {
        toml::from_str(text).map_err(|e| parse_err(describe(text, &e)))?
    } else {
        let mut table = extend(name, table, 0)?;
        // Optional terms a `key=false` switched off: switching one off again is no change
        // (a case that runs a variant without a term, under a user's `--set` without it).
        let mut off: Vec<String> = Vec::new();
        for s in sets {
            let turns_off = s
                .split_once('=')
                .filter(|(_, v)| v.trim() == "false")
                .map(|(k, _)| k.trim().to_string());
            if let Some(k) = &turns_off {
                if off.contains(k) {
                    continue;
                }
                let parts: Vec<&str> = k.split('.').collect();
                if table_at(&table, &parts) {
                    off.push(k.clone());
                }
            } else if let Some((k, _)) = s.split_once('=') {
                // Setting a term (or a key inside it) again brings it back: the last wins.
                let k = k.trim();
                off.retain(|o| k != o && !k.starts_with(&format!("{o}.")));
            }
            apply_set(&mut table, s)?;
        }
        // Through text again, so that an error has a position to name the field by.
        let merged = toml::to_string(&table).map_err(|e| parse_err(e.to_string()))?;
        toml::from_str(&merged).map_err(|e| {
            let after = if extends {
                "merged with its base"
            } else {
                "after --set overrides"
            };
            parse_err(format!("{after}: {}", describe(&merged, &e)))
        })?
    };
    let facts = validate::validate(&scene).map_err(|problems| SceneError::Invalid {
        path: name.to_string(),
        problems,
    })?;
    let derived = resolve::derive(&scene, facts);
    let resolved = Resolved {
        source: name.to_string(),
        scene,
        derived,
    };
    let d = &resolved.derived;
    tracing::info!(
        scene = %resolved.scene.scene.name,
        n_fluid = d.n_fluid,
        h = d.h,
        mass = d.particle_mass,
        dt_acoustic = d.dt_acoustic,
        dt_viscous = d.dt_viscous,
        dt_force = d.dt_force,
        mach = d.expected_mach,
        "resolved scene"
    );
    Ok(resolved)
}

/// A TOML error with the dotted field it is about (`fluid.spacing`, `walls[1].points`) in
/// front, found from the error's position: the table header above it and the key on its line.
pub(crate) fn describe(text: &str, e: &toml::de::Error) -> String {
    let msg = e.to_string();
    let Some(span) = e.span() else { return msg };
    let line_no = text[..span.start.min(text.len())].matches('\n').count();
    let mut table = String::new();
    let mut arrays: std::collections::HashMap<String, usize> = Default::default();
    for line in text.lines().take(line_no + 1) {
        let t = line.trim();
        if let Some(h) = t.strip_prefix("[[").and_then(|r| r.split_once("]]")) {
            let name = h.0.trim().to_string();
            let k = arrays
                .entry(name.clone())
                .and_modify(|k| *k += 1)
                .or_insert(0);
            table = format!("{name}[{k}]");
        } else if let Some(h) = t.strip_prefix('[').and_then(|r| r.split_once(']')) {
            table = h.0.trim().to_string();
        }
    }
    let line = text.lines().nth(line_no).unwrap_or("");
    if line.trim_start().starts_with('[') {
        // A table header: the message and its excerpt say all there is.
        return msg;
    }
    let key = line
        .split_once('=')
        .map(|(k, _)| k.trim().trim_matches('"'))
        .filter(|k| !k.is_empty() && !k.starts_with('['));
    let field = match (table.is_empty(), key) {
        (_, None) if table.is_empty() => return msg,
        (_, None) => table,
        (true, Some(k)) => k.to_string(),
        (false, Some(k)) => format!("{table}.{k}"),
    };
    format!("field {field}: {msg}")
}

/// Whether `parts` names a table in `table`.
fn table_at(table: &toml::Table, parts: &[&str]) -> bool {
    let mut cur = table;
    for (k, part) in parts.iter().enumerate() {
        match cur.get(*part) {
            Some(toml::Value::Table(_)) if k + 1 == parts.len() => return true,
            Some(toml::Value::Table(t)) => cur = t,
            _ => return false,
        }
    }
    false
}

/// Apply one `key.path=value` override. The value is a TOML literal (`0.02`, `true`,
/// `[1, 2]`, `{ phi = 0.01 }`); anything that does not parse as one is taken as a string.
/// Numeric path parts index arrays (`walls.0.condition=free-slip`).
fn apply_set(table: &mut toml::Table, assignment: &str) -> Result<(), SceneError> {
    let bad = |message: &str| SceneError::BadSet {
        assignment: assignment.to_string(),
        message: message.to_string(),
    };
    let (key, raw) = assignment
        .split_once('=')
        .ok_or_else(|| bad("expected key=value"))?;
    let key = key.trim();
    if key.is_empty() {
        return Err(bad("empty key"));
    }
    let value: toml::Value = match toml::from_str::<toml::Table>(&format!("v = {}", raw.trim())) {
        Ok(mut t) => t.remove("v").expect("just parsed"),
        Err(_) => toml::Value::String(raw.trim().to_string()),
    };
    let parts: Vec<&str> = key.split('.').collect();
    let mut root = toml::Value::Table(std::mem::take(table));
    let result = set_path(&mut root, &parts, value).map_err(|m| bad(&m));
    if let toml::Value::Table(t) = root {
        *table = t;
    }
    result
}

fn set_path(cur: &mut toml::Value, parts: &[&str], value: toml::Value) -> Result<(), String> {
    let (part, rest) = parts.split_first().expect("non-empty path");
    // `key=false` on a table switches the optional term it configures off.
    if let toml::Value::Table(t) = cur {
        if rest.is_empty()
            && value == toml::Value::Boolean(false)
            && matches!(t.get(*part), Some(toml::Value::Table(_)))
        {
            t.remove(*part);
            return Ok(());
        }
    }
    let slot = match cur {
        toml::Value::Table(t) => t
            .entry(part.to_string())
            .or_insert_with(|| toml::Value::Table(Default::default())),
        toml::Value::Array(a) => {
            let idx: usize = part
                .parse()
                .map_err(|_| format!("'{part}' indexes an array: use a number"))?;
            let len = a.len();
            a.get_mut(idx)
                .ok_or_else(|| format!("index {idx} out of range (the array has {len})"))?
        }
        _ => return Err(format!("'{part}' is below a value that is not a table")),
    };
    if rest.is_empty() {
        *slot = value;
        Ok(())
    } else {
        set_path(slot, rest, value)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene_text(r: &Resolved) -> String {
        toml::to_string(&r.scene).expect("a resolved scene serialises")
    }

    /// The embedded quick start is the reference scene with exactly the keys it names set:
    /// `extends` merges tables key by key and keeps the base's arrays of tables (walls,
    /// grids, profiles) that the extending file does not name.
    #[test]
    fn the_quick_start_is_the_reference_scene_with_its_overrides() {
        let quick = from_str(DEFAULT_SCENE_NAME, DEFAULT_SCENE, &[]).unwrap();
        let sets: Vec<String> = [
            "scene.name=\"quickstart\"",
            "scene.description=\"Quick start: the plunging breaker at Σ = 0.04 m for 30 s\"",
            "fluid.spacing=0.04",
            "time.end=30.0",
            "output.interval=1.0",
            "analysis.instantaneous_every=20",
            "analysis.average.start=10.0",
            "analysis.average.periods=10",
            "analysis.surface.detect_after=10.0",
        ]
        .map(String::from)
        .to_vec();
        let reference = from_str("plunging_breaker", EMBEDDED[0].1, &sets).unwrap();
        assert_eq!(scene_text(&quick), scene_text(&reference));
        assert_eq!(quick.scene.walls.len(), 2);
    }

    /// A term switched off twice stays off (a case's variant without a term under a user's
    /// `--set` without it); set again in between, the last assignment wins.
    #[test]
    fn a_term_switched_off_twice_stays_off() {
        let text = include_str!("../../verification/taylor_green/scene.toml");
        let on = from_str("tg", text, &[]).unwrap();
        assert!(on.scene.physics.density_diffusion.is_some());
        let twice = [
            "physics.density_diffusion=false".to_string(),
            "physics.density_diffusion=false".to_string(),
        ];
        let off = from_str("tg", text, &twice).unwrap();
        assert!(off.scene.physics.density_diffusion.is_none());
        // A boolean that is absent still takes `false`, and a bad value still fails.
        let one = from_str("tg", text, &["time.one_search=false".to_string()]).unwrap();
        assert!(!one.scene.time.one_search);
        assert!(from_str(
            "tg",
            text,
            &["physics.xsph=false".into(), "physics.xsph=3".into()]
        )
        .is_err());
    }

    /// An array of tables in the extending file replaces the base's whole; a missing base,
    /// a base of the wrong type and a chain that never ends are errors naming `extends`.
    #[test]
    fn extends_replaces_arrays_and_names_a_bad_base() {
        let dir = std::env::temp_dir().join(format!("sphflume-extends-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let base = dir.join("base.toml");
        std::fs::write(&base, EMBEDDED[0].1).unwrap();
        let child = dir.join("child.toml");
        let one_wall = "extends = \"base.toml\"\n[[walls]]\nname = \"box\"\npoints = [[20.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [20.0, -1.0]]\n";
        std::fs::write(&child, one_wall).unwrap();
        let table: toml::Table = toml::from_str(one_wall).unwrap();
        let merged = extend(&child.display().to_string(), table, 0).unwrap();
        assert_eq!(merged["walls"].as_array().map(Vec::len), Some(1));
        assert_eq!(merged["scene"]["name"].as_str(), Some("plunging_breaker"));
        for (text, what) in [
            ("extends = \"missing.toml\"\n", "missing.toml"),
            ("extends = 3\n", "extends = 3"),
            ("extends = \"child.toml\"\n", "at most 8"),
        ] {
            std::fs::write(&child, text).unwrap();
            let e = load(Some(&child), &[]).unwrap_err().to_string();
            assert!(e.contains("extends") && e.contains(what), "{e}");
        }
        let e = from_str("<text>", "extends = \"nowhere.toml\"\n", &[])
            .unwrap_err()
            .to_string();
        assert!(e.contains("plunging_breaker.toml"), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
