//! Checkpoints: the complete state of a run (solver, frame schedule, every sink's state) in
//! one file, so that `sphflume run --resume DIR` continues bitwise as if never stopped.
//!
//! The integrator has no random state; what carries over between steps is the particles,
//! t, step, the last Δt and |a|max (the next Δt depends on them), the penetration count,
//! and the leapfrog's stored half-drift rates. Ghosts, cells and neighbour lists are rebuilt
//! from positions at every stage, so they are not stored.
use super::Simulation;
use crate::particles::FluidParticles;
use crate::real::{Real, Vec2};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The file starts with `MAGIC`, then a little-endian header: the format version (u32), the
/// FNV-1a hash of the stored scene (u64), the payload's length (u64) and its CRC-32 (u32);
/// the payload (postcard) follows. Format 1 had the magic `sphflume-ckpt-1\n` and no header;
/// format 2 an analysis state without the last nominal sample time; format 3 dense f64
/// accumulators of every field in every phase bin.
const MAGIC: &[u8; 16] = b"sphflume-ckpt-4\n";
/// The checkpoint format this build writes and reads.
pub const FORMAT: u32 = 4;
const HEADER: usize = MAGIC.len() + 4 + 8 + 8 + 4;

/// FNV-1a (64 bit) of a scene's TOML: identifies the scene a checkpoint belongs to.
pub fn scene_hash(scene: &str) -> u64 {
    scene.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// The solver's state between two steps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SolverState {
    /// Fluid particles in their current order.
    pub fluid: FluidParticles,
    /// Time (s).
    pub t: Real,
    /// Steps taken.
    pub step: u64,
    /// Last Δt (s).
    pub dt: Real,
    /// |a|max of the last force pass (m/s²).
    pub acc_max: Real,
    /// Wall penetrations corrected so far.
    pub penetrations: u64,
    /// Leapfrog: the last second-half-drift rates, when valid.
    pub rates: Option<(Vec<Vec2>, Vec<Real>)>,
}

/// Where the run loop is in its frame and checkpoint schedules.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Schedule {
    /// Next frame time per sink (s).
    pub next: Vec<Real>,
    /// Step of the last output-schedule frame.
    pub last_frame_step: u64,
    /// Output-schedule frames so far.
    pub frames: u64,
    /// Next checkpoint time (s).
    pub next_checkpoint: Real,
}

/// Everything needed to continue a run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Checkpoint {
    /// Build that wrote it.
    pub version: String,
    /// The resolved scene (TOML).
    pub scene: String,
    /// Solver state.
    pub solver: SolverState,
    /// Run-loop schedule.
    pub schedule: Schedule,
    /// Each sink's state by sink name.
    pub sinks: Vec<(String, Vec<u8>)>,
}

impl Checkpoint {
    /// Write atomically (temporary name, then a durable rename): a checkpoint on disk is
    /// always whole, and a failed write leaves the previous one as it was.
    pub fn write(&self, path: &Path) -> Result<(), String> {
        let err = |e: postcard::Error| format!("{}: {e}", path.display());
        let parts = self.payload_parts().map_err(err)?;
        let mut crc = crc32fast::Hasher::new();
        let mut len = 0u64;
        for p in &parts {
            crc.update(p);
            len += p.len() as u64;
        }
        let mut head = Vec::with_capacity(HEADER);
        head.extend_from_slice(MAGIC);
        head.extend_from_slice(&FORMAT.to_le_bytes());
        head.extend_from_slice(&scene_hash(&self.scene).to_le_bytes());
        head.extend_from_slice(&len.to_le_bytes());
        head.extend_from_slice(&crc.finalize().to_le_bytes());
        let mut all: Vec<&[u8]> = vec![&head];
        all.extend(parts.iter().map(|p| p.as_ref()));
        crate::durable::write_atomic_parts(path, &all)
            .map_err(|e| format!("{}: {e}", path.display()))
    }

    /// The postcard payload in pieces whose concatenation is `postcard::to_stdvec(self)`:
    /// the sinks' states (the analysis' accumulators, most of the file) are written from
    /// where they are instead of being copied into one buffer. Postcard writes a struct as
    /// its fields in order and a sequence as its varint length, then its elements.
    fn payload_parts(&self) -> Result<Vec<std::borrow::Cow<'_, [u8]>>, postcard::Error> {
        use std::borrow::Cow;
        let head = (&self.version, &self.scene, &self.solver, &self.schedule);
        let mut parts = vec![Cow::Owned(postcard::to_stdvec(&head)?)];
        parts.push(Cow::Owned(postcard::to_stdvec(&self.sinks.len())?));
        for (name, bytes) in &self.sinks {
            let mut p = postcard::to_stdvec(name)?;
            p.extend(postcard::to_stdvec(&bytes.len())?);
            parts.push(Cow::Owned(p));
            parts.push(Cow::Borrowed(bytes.as_slice()));
        }
        Ok(parts)
    }

    /// Read and check it: the magic, the format version, the length and checksum of the
    /// payload, and that the stored scene is the one the header names. Each refusal is one
    /// line naming the file and what is wrong.
    pub fn read(path: &Path) -> Result<Self, String> {
        let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let bad = |what: String| format!("{}: {what}", path.display());
        if bytes.len() >= 16 && bytes.starts_with(b"sphflume-ckpt-") && &bytes[..16] != MAGIC {
            return Err(bad(format!(
                "checkpoint format {:?} of another sphflume build (this one reads format {FORMAT}); \
                 resume it with the build that wrote it",
                String::from_utf8_lossy(&bytes[14..15])
            )));
        }
        if bytes.len() < MAGIC.len() || &bytes[..MAGIC.len()] != MAGIC {
            return Err(bad(format!(
                "not a sphflume checkpoint (expected the header {:?})",
                String::from_utf8_lossy(MAGIC).trim()
            )));
        }
        if bytes.len() < HEADER {
            return Err(bad(format!(
                "damaged checkpoint: {} bytes, shorter than its {HEADER}-byte header",
                bytes.len()
            )));
        }
        let u32_at = |o: usize| u32::from_le_bytes(bytes[o..o + 4].try_into().expect("4 bytes"));
        let u64_at = |o: usize| u64::from_le_bytes(bytes[o..o + 8].try_into().expect("8 bytes"));
        let format = u32_at(16);
        if format != FORMAT {
            return Err(bad(format!(
                "checkpoint format {format}, this build reads format {FORMAT}"
            )));
        }
        let (hash, len, crc) = (u64_at(20), u64_at(28), u32_at(36));
        let payload = &bytes[HEADER..];
        if payload.len() as u64 != len {
            return Err(bad(format!(
                "damaged checkpoint: {} bytes of payload where the header says {len} (a torn write)",
                payload.len()
            )));
        }
        let actual = crc32fast::hash(payload);
        if actual != crc {
            return Err(bad(format!(
                "damaged checkpoint: CRC-32 {actual:08x} where the header says {crc:08x}"
            )));
        }
        let ck: Self =
            postcard::from_bytes(payload).map_err(|e| bad(format!("damaged checkpoint: {e}")))?;
        if scene_hash(&ck.scene) != hash {
            return Err(bad(
                "damaged checkpoint: its scene is not the one its header names".into(),
            ));
        }
        Ok(ck)
    }

    /// The state stored for sink `name`.
    pub fn sink(&self, name: &str) -> Option<&[u8]> {
        self.sinks
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, b)| b.as_slice())
    }
}

impl Simulation {
    /// The state to store in a checkpoint.
    pub fn save_state(&self) -> SolverState {
        SolverState {
            fluid: self.fluid.clone(),
            t: self.t,
            step: self.step,
            dt: self.dt,
            acc_max: self.acc_max,
            penetrations: self.penetrations,
            rates: self
                .rates_valid
                .then(|| (self.ws.vx.clone(), self.ws.drho.clone())),
        }
    }

    /// Continue from `s` (the simulation must be built from the same scene).
    pub fn restore_state(&mut self, s: SolverState) -> Result<(), String> {
        let n = s.fluid.len();
        if n != self.fluid.len() {
            return Err(format!(
                "checkpoint holds {n} fluid particles, the scene makes {}",
                self.fluid.len()
            ));
        }
        let f = &s.fluid;
        for (what, len) in [
            ("vel", f.vel.len()),
            ("rho", f.rho.len()),
            ("p", f.p.len()),
            ("mass", f.mass.len()),
            ("id", f.id.len()),
        ] {
            if len != n {
                return Err(format!("checkpoint: {what} has {len} values, pos has {n}"));
            }
        }
        self.fluid = s.fluid;
        self.t = s.t;
        self.step = s.step;
        self.dt = s.dt;
        self.acc_max = s.acc_max;
        self.penetrations = s.penetrations;
        self.rates_valid = false;
        if let Some((vx, drho)) = s.rates {
            if vx.len() != n || drho.len() != n {
                return Err("checkpoint: stored rates do not match the particles".into());
            }
            self.ws.vx = vx;
            self.ws.drho = drho;
            self.rates_valid = true;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The pieces `write` puts on disk are byte for byte the payload `read` decodes.
    #[test]
    fn payload_parts_concatenate_to_the_postcard_payload() {
        let fluid = FluidParticles {
            pos: vec![[0.5, -0.25]; 3],
            rho: vec![1000.0; 3],
            ..Default::default()
        };
        let ck = Checkpoint {
            version: "v".into(),
            scene: "[scene]\nname = \"x\"\n".into(),
            solver: SolverState {
                fluid,
                t: 1.25,
                step: 7,
                dt: 1e-3,
                acc_max: 9.81,
                penetrations: 2,
                rates: Some((vec![[1.0, 2.0]], vec![3.0])),
            },
            schedule: Schedule {
                next: vec![0.5, 1.0],
                last_frame_step: 3,
                frames: 4,
                next_checkpoint: 2.0,
            },
            // Lengths past one varint byte (128) as well.
            sinks: vec![("a".into(), vec![7; 3]), ("analysis".into(), vec![1; 300])],
        };
        let joined: Vec<u8> = ck.payload_parts().unwrap().concat();
        assert_eq!(joined, postcard::to_stdvec(&ck).unwrap());
    }
}
