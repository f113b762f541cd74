//! Time and phase averages per grid node, wet-conditional, by Welford's update (one pass,
//! no stored samples, numerically stable for the paper's 30–40-wave windows).
use crate::real::Real;

/// Running count, mean and sum of squared deviations of several fields on n nodes.
/// A NaN sample is a dry node: it is not counted.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Welford {
    /// Nodes.
    pub nodes: usize,
    /// Fields.
    pub nf: usize,
    /// Samples seen (wet or dry).
    pub samples: u64,
    /// Wet samples per node and field (field-major: f·nodes + k).
    pub count: Vec<u32>,
    mean: Vec<Real>,
    m2: Vec<Real>,
}

impl Welford {
    /// Empty accumulator.
    pub fn new(nodes: usize, nf: usize) -> Self {
        Self {
            nodes,
            nf,
            samples: 0,
            count: vec![0; nodes * nf],
            mean: vec![0.0; nodes * nf],
            m2: vec![0.0; nodes * nf],
        }
    }

    /// Add one sample of every field (`fields[f][k]`).
    pub fn add(&mut self, fields: &[&[Real]]) {
        assert_eq!(fields.len(), self.nf);
        self.samples += 1;
        for (f, v) in fields.iter().enumerate() {
            assert_eq!(v.len(), self.nodes);
            let o = f * self.nodes;
            for (k, &x) in v.iter().enumerate() {
                if x.is_nan() {
                    continue;
                }
                let i = o + k;
                self.count[i] += 1;
                let d = x - self.mean[i];
                self.mean[i] += d / self.count[i] as Real;
                self.m2[i] += d * (x - self.mean[i]);
            }
        }
    }

    /// Wet-conditional mean of field `f` (NaN where never wet).
    pub fn mean(&self, f: usize) -> Vec<Real> {
        let o = f * self.nodes;
        (0..self.nodes)
            .map(|k| {
                if self.count[o + k] > 0 {
                    self.mean[o + k]
                } else {
                    Real::NAN
                }
            })
            .collect()
    }

    /// Root-mean-square deviation about the mean (population form), NaN where never wet.
    pub fn rms(&self, f: usize) -> Vec<Real> {
        let o = f * self.nodes;
        (0..self.nodes)
            .map(|k| {
                let n = self.count[o + k];
                if n > 0 {
                    (self.m2[o + k] / n as Real).max(0.0).sqrt()
                } else {
                    Real::NAN
                }
            })
            .collect()
    }

    /// Wet samples of field `f` per node.
    pub fn counts(&self, f: usize) -> Vec<u32> {
        self.count[f * self.nodes..(f + 1) * self.nodes].to_vec()
    }

    /// Fraction of samples in which field `f` was wet.
    pub fn wet_fraction(&self, f: usize) -> Vec<Real> {
        let s = self.samples.max(1) as Real;
        self.counts(f).iter().map(|&c| c as Real / s).collect()
    }
}

/// Phase bins of one period: bin k is centred on phase k/N (covers [(k − ½)/N, (k + ½)/N)),
/// so samples taken every T/N from the reference time fall on bin centres exactly.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PhaseAverage {
    /// Period T (s).
    pub period: Real,
    /// Reference time t₀ (phase 0), s.
    pub reference_time: Real,
    /// One accumulator per bin.
    pub bins: Vec<Welford>,
}

impl PhaseAverage {
    /// `n_bins` bins of `nodes` nodes and `nf` fields.
    pub fn new(period: Real, reference_time: Real, n_bins: usize, nodes: usize, nf: usize) -> Self {
        Self {
            period,
            reference_time,
            bins: vec![Welford::new(nodes, nf); n_bins],
        }
    }

    /// The bin of time t.
    pub fn bin(&self, t: Real) -> usize {
        let n = self.bins.len();
        let phase = ((t - self.reference_time) / self.period).rem_euclid(1.0);
        ((phase * n as Real).round() as usize) % n
    }

    /// Add a sample at time t.
    pub fn add(&mut self, t: Real, fields: &[&[Real]]) {
        let b = self.bin(t);
        self.bins[b].add(fields);
    }

    /// Bin-centre times after the reference time, s.
    pub fn phase_times(&self) -> Vec<Real> {
        let n = self.bins.len() as Real;
        (0..self.bins.len())
            .map(|k| k as Real * self.period / n)
            .collect()
    }
}
