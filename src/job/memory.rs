//! The memory a run will need, estimated from the resolved scene before it starts, and the
//! refusal of a scene that cannot fit the machine.
//!
//! Bytes per item, from the arrays the solver and the analysis hold (`Real` = f64):
//! - a fluid particle: 248 (particles 60, the pair loops' combined arrays 88, fluid-only
//!   rates and corrections 72, the cell list 24, list offsets 4), +120 with k-ε, +32 with
//!   the filtered strain, +24 with shifting, +8 with a friction wall;
//! - a neighbour pair: 20 (index, W, ∇W/r), π(2h/Σ)² − 1 pairs per particle at full
//!   support (fluid–fluid pairs are stored both ways);
//! - a ghost: 192 (+24 with k-ε), three rows (2h/Σ) along every wall;
//! - a grid node: the time mean's Welford accumulator (count, mean, M2) of the grid's 11
//!   fields is 220 bytes; a phase bin's holds 5 fields (8 with a VTK series of k-ε bins) in
//!   f32 with the rms of two, 48 bytes (72); on the surface grid a ring of recent frames
//!   (88 per node each) for the splash-down figures;
//! - the analysis' per-frame work (interpolation, the grids' frames, the k-d tree):
//!   about 220 bytes per particle and 250 per node of the largest grid;
//! - a checkpoint: the accumulators are serialised from where they are (never-wet slots
//!   left out) and written in pieces, so while one is written the analysis' memory is
//!   needed at most twice over (once when every node is wet); the file holds a count as a
//!   varint (1–2 bytes), an f64 value 8 and an f32 4.
use crate::analysis::average::Welford;
use crate::real::Real;
use crate::scene::Resolved;
use std::path::Path;

/// Estimated bytes, by part.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MemoryEstimate {
    /// Particles, ghosts, neighbour lists.
    pub solver: u64,
    /// Of `solver`: the neighbour lists.
    pub pairs: u64,
    /// The analysis' accumulators (time and phase means, the surface grid's ring).
    pub analysis: u64,
    /// The largest per-frame working set (interpolation, output frames).
    pub frame: u64,
    /// What writing a checkpoint adds on top of `solver + analysis`.
    pub checkpoint_extra: u64,
    /// The size of a checkpoint file.
    pub checkpoint_file: u64,
    /// Which setting to change to need less, for the message when it does not fit.
    pub largest: &'static str,
}

impl MemoryEstimate {
    /// From the resolved scene.
    pub fn of(r: &Resolved) -> Self {
        let s = &r.scene;
        let n = r.derived.n_fluid as Real;
        let sp = s.fluid.spacing;
        let ke = s.physics.turbulence.is_some();
        let mut per_particle = 248.0;
        if let Some(t) = &s.physics.turbulence {
            per_particle += 120.0;
            if t.strain == crate::scene::StrainScale::Filtered {
                per_particle += 32.0;
            }
        }
        if s.physics.shifting.is_some() {
            per_particle += 24.0;
        }
        if s.walls.iter().any(|w| w.friction.is_some()) {
            per_particle += 8.0;
        }
        let support = r.derived.support_radius / sp;
        let pairs = n * (std::f64::consts::PI * support * support - 1.0).max(0.0);
        let pair_bytes = 20.0 * pairs;
        let wall_length: Real = s
            .walls
            .iter()
            .map(|w| w.points.windows(2).map(|p| dist(p[0], p[1])).sum::<Real>())
            .sum();
        let ghosts = support * wall_length / sp;
        let solver = n * per_particle + pair_bytes + ghosts * (192.0 + if ke { 24.0 } else { 0.0 });

        let (mut analysis, mut analysis_file, mut frame) = (0.0, 0.0, 0.0);
        if let Some(a) = &s.analysis {
            let grids = a.grids(sp);
            let surface_grid = a
                .surface
                .enabled
                .then(|| {
                    a.surface
                        .grid
                        .clone()
                        .or_else(|| grids.first().map(|g| g.name.clone()))
                })
                .flatten();
            let interval = a.interval.unwrap_or(s.output.interval);
            for g in &grids {
                let nodes = g.len() as Real;
                let (mut per_node, mut file_per_node) = (0.0, 0.0);
                if let Some(av) = &a.average {
                    let phase_fields = if a.vtk_series && ke { 8 } else { 5 };
                    let bin = Welford::<f32>::bytes_per_node(phase_fields, 2) as Real;
                    per_node += Welford::<f64>::bytes_per_node(11, 11) as Real;
                    per_node += bin * av.phase_bins as Real;
                    file_per_node += 11.0 * (2.0 + 8.0 + 8.0)
                        + av.phase_bins as Real * (phase_fields as Real * (2.0 + 4.0) + 8.0);
                    if surface_grid.as_deref() == Some(g.name.as_str()) {
                        let ring = 0.3 * av.period / interval + 1.0 + 3.0;
                        per_node += 88.0 * ring;
                        file_per_node += 88.0 * ring;
                    }
                }
                analysis += nodes * per_node;
                analysis_file += nodes * file_per_node;
                // Every grid's frame (88 per node) and the working set of the one being
                // interpolated.
                frame += 88.0 * nodes;
                frame = frame.max(250.0 * nodes);
            }
            frame += 220.0 * n;
        }
        // Output frames (VTK, HDF5) are one at a time, about 250 bytes per particle.
        let frame = frame.max(250.0 * n);
        let checkpoint_file = analysis_file + 60.0 * n + if ke { 24.0 * n } else { 0.0 };
        let checkpoint_extra = analysis_file + 180.0 * n;
        let largest = if analysis > solver {
            if s.analysis
                .as_ref()
                .and_then(|a| a.average.as_ref())
                .is_some_and(|av| av.phase_bins > 1)
            {
                "fewer analysis.average.phase_bins, or a smaller extent (x, z) or a coarser spacing of the largest analysis grid"
            } else {
                "a smaller extent (x, z) or a coarser spacing of the largest analysis grid"
            }
        } else {
            "a larger fluid.spacing (fewer particles)"
        };
        Self {
            solver: solver as u64,
            pairs: pair_bytes as u64,
            analysis: analysis as u64,
            frame: frame as u64,
            checkpoint_extra: checkpoint_extra as u64,
            checkpoint_file: checkpoint_file as u64,
            largest,
        }
    }

    /// Peak while running (no checkpoint being written).
    pub fn running(&self) -> u64 {
        self.solver + self.analysis + self.frame
    }

    /// Peak while a checkpoint is written (periodically, or on SIGINT/SIGTERM).
    pub fn with_checkpoint(&self) -> u64 {
        self.solver + self.analysis + self.frame.max(self.checkpoint_extra)
    }

    /// One line for the log and `sphflume check`.
    pub fn describe(&self) -> String {
        format!(
            "estimated peak memory {} ({} while a checkpoint is written): particles and ghosts \
             {}, neighbour lists {}, analysis accumulators {}, per-frame work {}; checkpoint \
             file {}",
            human(self.running()),
            human(self.with_checkpoint()),
            human(self.solver - self.pairs),
            human(self.pairs),
            human(self.analysis),
            human(self.frame),
            human(self.checkpoint_file)
        )
    }
}

fn dist(a: [Real; 2], b: [Real; 2]) -> Real {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

/// Bytes in MB or GB.
pub fn human(b: u64) -> String {
    let b = b as Real;
    if b >= 1e9 {
        format!("{:.2} GB", b / 1e9)
    } else {
        format!("{:.0} MB", b / 1e6)
    }
}

/// The memory this process may use: the machine's (MemTotal) or, inside a container or a
/// batch job, the smallest limit of its cgroup and the cgroup's ancestors (v2 `memory.max`,
/// v1 `memory.limit_in_bytes`), if smaller. None where nothing can be read.
pub fn machine_memory() -> Option<u64> {
    let total = std::fs::read_to_string("/proc/meminfo").ok().and_then(|s| {
        s.lines()
            .find(|l| l.starts_with("MemTotal:"))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|kb| kb.parse::<u64>().ok())
            .map(|kb| kb * 1024)
    });
    let cgroup = std::fs::read_to_string("/proc/self/cgroup")
        .ok()
        .and_then(|s| cgroup_limit(&s, Path::new("/sys/fs/cgroup")));
    match (total, cgroup) {
        (Some(t), Some(c)) => Some(t.min(c)),
        (t, c) => t.or(c),
    }
}

/// The smallest memory limit along this process's cgroup path (`/proc/self/cgroup` text)
/// under `root`: v2 (`0::/path`, file `memory.max`) or v1 (`N:memory:/path`, file
/// `memory/…/memory.limit_in_bytes`). "max" and v1's huge "unlimited" values are no limit.
pub fn cgroup_limit(proc_cgroup: &str, root: &Path) -> Option<u64> {
    let mut best: Option<u64> = None;
    for line in proc_cgroup.lines() {
        let mut f = line.splitn(3, ':');
        let (_, controllers, path) = (f.next()?, f.next()?, f.next()?);
        let (base, file) = if controllers.is_empty() {
            (root.to_path_buf(), "memory.max")
        } else if controllers.split(',').any(|c| c == "memory") {
            (root.join("memory"), "memory.limit_in_bytes")
        } else {
            continue;
        };
        let mut dir = base.join(path.trim_start_matches('/'));
        loop {
            if let Some(v) = std::fs::read_to_string(dir.join(file))
                .ok()
                .and_then(|s| s.trim().parse::<u64>().ok())
                .filter(|&v| v < 1 << 60)
            {
                best = Some(best.map_or(v, |b| b.min(v)));
            }
            if dir == base || !dir.pop() {
                break;
            }
        }
    }
    best
}

/// Refuse a scene whose run cannot fit in `available` bytes (a checkpoint can be asked for
/// at any moment by a signal, so the peak with one counts). The message names the source,
/// the estimate, the memory there is and the setting to change.
pub fn check_fits(r: &Resolved, available: Option<u64>) -> Result<MemoryEstimate, String> {
    let e = MemoryEstimate::of(r);
    if let Some(avail) = available {
        if e.with_checkpoint() > avail {
            return Err(format!(
                "{}: the run would need about {} (solver {}, analysis accumulators {}, \
                 checkpoint {}) and this machine has {}; allowed: a scene that fits, e.g. with \
                 {}",
                r.source,
                human(e.with_checkpoint()),
                human(e.solver),
                human(e.analysis),
                human(e.checkpoint_extra),
                human(avail),
                e.largest
            ));
        }
    }
    Ok(e)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_scene_is_refused_only_above_the_memory_there_is_naming_what_dominates() {
        // The quick start: about 150 MB running and 260 MB while a checkpoint is written,
        // nearly all of it the two grids' 40-bin phase accumulators.
        let r = crate::scene::load(None, &[]).unwrap();
        let e = MemoryEstimate::of(&r);
        assert!(e.analysis > 10 * e.solver, "{e:?}");
        assert!(check_fits(&r, Some(e.with_checkpoint() + 1)).is_ok());
        let msg = check_fits(&r, Some(e.with_checkpoint() - 1)).unwrap_err();
        assert!(msg.contains("fewer analysis.average.phase_bins"), "{msg}");
        // Without an analysis the particles dominate: a coarser Σ is the remedy.
        let r = crate::scene::load(Some(Path::new("pipelines/dam_break.toml")), &[]).unwrap();
        let e = MemoryEstimate::of(&r);
        let msg = check_fits(&r, Some(e.with_checkpoint() / 2)).unwrap_err();
        assert!(msg.contains("a larger fluid.spacing"), "{msg}");
        assert!(check_fits(&r, None).is_ok(), "unknown memory: no refusal");
    }

    #[test]
    fn the_smallest_limit_along_the_cgroup_path_counts() {
        // A batch job's cgroup under a machine slice: v2, the job's 4 GB below the slice's
        // 8 GB; "max" is no limit.
        let root = tempfile::tempdir().unwrap();
        let job = root.path().join("slice/job7");
        std::fs::create_dir_all(&job).unwrap();
        std::fs::write(root.path().join("memory.max"), "max\n").unwrap();
        std::fs::write(root.path().join("slice/memory.max"), "8000000000\n").unwrap();
        std::fs::write(job.join("memory.max"), "4000000000\n").unwrap();
        assert_eq!(
            cgroup_limit("0::/slice/job7\n", root.path()),
            Some(4_000_000_000)
        );
        std::fs::write(job.join("memory.max"), "max\n").unwrap();
        assert_eq!(
            cgroup_limit("0::/slice/job7\n", root.path()),
            Some(8_000_000_000)
        );
        // v1: the memory controller's line; v1's "unlimited" (about 2^63) is no limit.
        let v1 = root.path().join("memory/docker/abc");
        std::fs::create_dir_all(&v1).unwrap();
        std::fs::write(v1.join("memory.limit_in_bytes"), "9223372036854771712\n").unwrap();
        assert_eq!(
            cgroup_limit("4:memory:/docker/abc\n2:cpu:/x\n", root.path()),
            None
        );
        std::fs::write(v1.join("memory.limit_in_bytes"), "2147483648\n").unwrap();
        assert_eq!(
            cgroup_limit("4:memory:/docker/abc\n", root.path()),
            Some(2_147_483_648)
        );
    }
}
