use crate::solver::{FrameSink, Simulation};
use std::io::Write;
use std::path::{Path, PathBuf};

/// `diagnostics.csv`: one row per frame (or per step), flushed as it goes so that a
/// stopped run keeps every row up to the stop; written as `diagnostics.part.csv` and renamed
/// when the run ends, so a killed run leaves no truncated row under the final name.
pub struct DiagnosticsCsv {
    path: PathBuf,
    tmp: PathBuf,
    out: Option<std::io::BufWriter<std::fs::File>>,
    every_step: bool,
    rows: u64,
}

impl DiagnosticsCsv {
    /// Column header.
    pub const HEADER: &'static str =
        "t,dt,step,max_mach,total_mass,kinetic,potential,penetrations,n_ghosts,rho_dev_min,rho_dev_max";

    /// Create the file and write the header.
    pub fn create(path: &Path, every_step: bool) -> std::io::Result<Self> {
        let tmp = crate::durable::part_path(path);
        let mut out = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        // One comment line names the build; the resolved scene is resolved.toml beside it.
        writeln!(out, "# sphflume {}; scene: resolved.toml", crate::VERSION)?;
        writeln!(out, "{}", Self::HEADER)?;
        out.flush()?;
        Ok(Self {
            path: path.to_path_buf(),
            tmp,
            out: Some(out),
            every_step,
            rows: 0,
        })
    }

    /// Continue after a checkpoint (`state`: rows written by then): the rows up to the
    /// checkpoint are kept from the file under its final or temporary name, later ones dropped.
    pub fn resume(path: &Path, every_step: bool, state: &[u8]) -> Result<Self, String> {
        let rows: u64 =
            postcard::from_bytes(state).map_err(|e| format!("checkpoint, diagnostics: {e}"))?;
        let tmp = crate::durable::part_path(path);
        let src = if path.exists() { path } else { tmp.as_path() };
        let text = std::fs::read_to_string(src).map_err(|e| format!("{}: {e}", src.display()))?;
        let keep: Vec<&str> = text.lines().take(2 + rows as usize).collect();
        if keep.len() != 2 + rows as usize {
            return Err(format!(
                "{}: {} rows, the checkpoint needs {rows}",
                src.display(),
                keep.len().saturating_sub(2)
            ));
        }
        let mut body = keep.join("\n");
        body.push('\n');
        std::fs::write(&tmp, body).map_err(|e| format!("{}: {e}", tmp.display()))?;
        if path.exists() {
            std::fs::remove_file(path).map_err(|e| format!("{}: {e}", path.display()))?;
        }
        let f = std::fs::OpenOptions::new()
            .append(true)
            .open(&tmp)
            .map_err(|e| format!("{}: {e}", tmp.display()))?;
        Ok(Self {
            path: path.to_path_buf(),
            tmp,
            out: Some(std::io::BufWriter::new(f)),
            every_step,
            rows,
        })
    }

    fn row(&mut self, sim: &Simulation) -> Result<(), String> {
        let d = sim.diagnostics();
        let Some(out) = self.out.as_mut() else {
            return Err(format!("{}: already closed", self.path.display()));
        };
        writeln!(
            out,
            "{:.9},{:.6e},{},{:.6e},{:.9e},{:.9e},{:.9e},{},{},{:.6e},{:.6e}",
            d.t,
            d.dt,
            d.step,
            d.max_mach,
            d.total_mass,
            d.kinetic,
            d.potential,
            d.penetrations,
            d.n_ghosts,
            d.rho_range[0],
            d.rho_range[1]
        )
        .and_then(|_| out.flush())
        .map_err(|e| format!("{}: {e}", self.tmp.display()))?;
        self.rows += 1;
        Ok(())
    }
}

impl FrameSink for DiagnosticsCsv {
    fn name(&self) -> &'static str {
        "diagnostics.csv"
    }
    fn checkpoint(&mut self) -> Result<Vec<u8>, String> {
        // The rows the checkpoint counts are on the disk before it is.
        if let Some(out) = self.out.as_mut() {
            out.flush()
                .and_then(|_| out.get_ref().sync_all())
                .map_err(|e| format!("{}: {e}", self.tmp.display()))?;
        }
        postcard::to_stdvec(&self.rows).map_err(|e| e.to_string())
    }
    fn finish(&mut self, _sim: &Simulation) -> Result<(), String> {
        if let Some(mut out) = self.out.take() {
            out.flush()
                .map_err(|e| format!("{}: {e}", self.tmp.display()))?;
            drop(out);
            crate::durable::commit_part(&self.tmp, &self.path)
                .map_err(|e| format!("{}: {e}", self.path.display()))?;
        }
        Ok(())
    }
    fn frame(&mut self, sim: &Simulation) -> Result<(), String> {
        if self.every_step && sim.step > 0 {
            return Ok(());
        }
        self.row(sim)
    }
    fn step(&mut self, sim: &Simulation) -> Result<(), String> {
        if self.every_step {
            self.row(sim)?;
        }
        Ok(())
    }
}
