use super::CellList;
use crate::kernel::Kernel;
use crate::real::{dot, sub, Real, Vec2};
use rayon::prelude::*;

/// Query particles per chunk. Chunks are the unit of parallel work and of storage, and
/// sums inside a chunk run in a fixed order, so results do not depend on the thread count.
pub const CHUNK: usize = 256;

/// Neighbours of the query particles `start..start + len` (self excluded), CSR:
/// pairs of local query `a` are `offsets[a]..offsets[a + 1]`.
#[derive(Debug, Default, Clone)]
pub struct NeighbourChunk {
    /// Index of the first query particle.
    pub start: usize,
    /// CSR offsets, `len + 1` entries.
    pub offsets: Vec<u32>,
    /// Neighbour index j (into the searched array: fluid first, then ghosts).
    pub j: Vec<u32>,
    /// W(r_ij).
    pub w: Vec<Real>,
    /// (dW/dr)/r at r_ij, so ∇ᵢWᵢⱼ = dwr · (xᵢ − xⱼ).
    pub dwr: Vec<Real>,
}

impl NeighbourChunk {
    /// Number of query particles.
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }
    /// True when the chunk holds no query particle.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Per-chunk neighbour lists of the first `n_query` particles of the searched array.
#[derive(Debug, Default, Clone)]
pub struct NeighbourList {
    /// The chunks, in query order.
    pub chunks: Vec<NeighbourChunk>,
}

impl NeighbourList {
    /// Rebuild: queries are `pos[..n_query]`, candidates all of `pos` (as indexed by `cells`,
    /// which must have been built on `pos` with radius ≥ the kernel's support).
    pub fn build<K: Kernel>(&mut self, kernel: &K, cells: &CellList, pos: &[Vec2], n_query: usize) {
        self.build_within(kernel, cells, pos, n_query, kernel.support_radius());
    }

    /// [`Self::build`] keeping every pair closer than `cutoff` ≥ the support (W = 0 beyond
    /// it), so that [`Self::refresh`] after a small move still holds every neighbour.
    pub fn build_within<K: Kernel>(
        &mut self,
        kernel: &K,
        cells: &CellList,
        pos: &[Vec2],
        n_query: usize,
        cutoff: Real,
    ) {
        let n_chunks = n_query.div_ceil(CHUNK);
        self.chunks.resize_with(n_chunks, Default::default);
        let r = cutoff.max(kernel.support_radius());
        let r2 = r * r;
        self.chunks.par_iter_mut().enumerate().for_each(|(c, ch)| {
            let start = c * CHUNK;
            let end = (start + CHUNK).min(n_query);
            ch.start = start;
            ch.offsets.clear();
            ch.j.clear();
            ch.w.clear();
            ch.dwr.clear();
            ch.offsets.push(0);
            // Phase 1: the pairs within the support, with r² parked in `w`. Every candidate
            // is written and the cursor advances only for a neighbour (branch-free: about
            // half the candidates are rejected, in no predictable order).
            let mut n = 0usize;
            for (i, &pi) in pos.iter().enumerate().take(end).skip(start) {
                let need = n + cells.candidate_count(pi);
                if ch.j.len() < need {
                    ch.j.resize(need + CHUNK, 0);
                    ch.w.resize(need + CHUNK, 0.0);
                }
                let (js, ws) = (&mut ch.j[..], &mut ch.w[..]);
                cells.for_each_candidate(pi, |j, pj| {
                    let d = sub(pi, pj);
                    let d2 = dot(d, d);
                    js[n] = j;
                    ws[n] = d2;
                    n += usize::from(d2 < r2 && j as usize != i);
                });
                ch.offsets.push(n as u32);
            }
            ch.j.truncate(n);
            ch.w.truncate(n);
            // Phase 2: W and (dW/dr)/r over contiguous r² (a branch-free loop the compiler
            // vectorises, instead of a kernel call inside the data-dependent filter above).
            ch.dwr.resize(ch.w.len(), 0.0);
            for (w, dwr) in ch.w.iter_mut().zip(ch.dwr.iter_mut()) {
                (*w, *dwr) = kernel.w_and_dwdr_over_r(w.sqrt());
            }
        });
    }

    /// W and (dW/dr)/r of the stored pairs at new positions `pos` (same indexing); pairs
    /// that left the support get zeros and add nothing to any sum.
    pub fn refresh<K: Kernel>(&mut self, kernel: &K, pos: &[Vec2]) {
        self.chunks.par_iter_mut().for_each(|ch| {
            // r² by gather, then the kernel over contiguous r² (vectorised), as in a build.
            for a in 0..ch.len() {
                let pi = pos[ch.start + a];
                for k in ch.offsets[a] as usize..ch.offsets[a + 1] as usize {
                    let d = sub(pi, pos[ch.j[k] as usize]);
                    ch.w[k] = dot(d, d);
                }
            }
            for (w, dwr) in ch.w.iter_mut().zip(ch.dwr.iter_mut()) {
                (*w, *dwr) = kernel.w_and_dwdr_over_r(w.sqrt());
            }
        });
    }

    /// Total number of stored pairs.
    pub fn num_pairs(&self) -> usize {
        self.chunks.iter().map(|c| c.j.len()).sum()
    }
}
