//! Time and phase averages per grid node, wet-conditional, by Welford's update (one pass,
//! no stored samples, numerically stable for the paper's 30–40-wave windows).
use crate::real::Real;
use serde::de::{DeserializeOwned, Error as _};
use serde::ser::{SerializeSeq, SerializeStruct};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// The precision an accumulator stores its means and squared deviations in: f64 for the
/// time means, f32 for the phase bins (40 per grid node on the reference scene). Each update
/// is computed in `Real` and rounded once when stored; Welford's update adds no cancellation,
/// so over a 30-wave window an f32 phase mean carries a relative rounding of order
/// √30 · 6e-8 ≈ 3e-7, below the f32 the phase files are written in anyway.
pub trait Store:
    Copy + Default + PartialEq + std::fmt::Debug + Serialize + DeserializeOwned + Send + Sync
{
    /// As `Real`.
    fn get(self) -> Real;
    /// From `Real`, rounded to the storage precision.
    fn put(x: Real) -> Self;
}

impl Store for f64 {
    #[inline(always)]
    fn get(self) -> Real {
        self
    }
    #[inline(always)]
    fn put(x: Real) -> Self {
        x
    }
}

impl Store for f32 {
    #[inline(always)]
    fn get(self) -> Real {
        self as Real
    }
    #[inline(always)]
    fn put(x: Real) -> Self {
        x as f32
    }
}

/// Running count, mean and sum of squared deviations of several fields on n nodes; the
/// squared deviations only of the first `m2_fields` fields (the ones whose rms is read).
/// A NaN sample is a dry node: it is not counted.
///
/// Serialised sparse: the means and squared deviations of never-wet node–field slots (count
/// 0, value 0) are left out, so that a checkpoint does not store the air above the water
/// and the ground under the beach.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Welford<S: Store = Real> {
    /// Nodes.
    pub nodes: usize,
    /// Fields.
    pub nf: usize,
    /// Fields `0..m2_fields` keep their squared deviations (rms).
    pub m2_fields: usize,
    /// Samples seen (wet or dry).
    pub samples: u64,
    /// Wet samples per node and field (field-major: f·nodes + k).
    pub count: Vec<u32>,
    mean: Vec<S>,
    m2: Vec<S>,
}

impl<S: Store> Welford<S> {
    /// Empty accumulator, rms of every field.
    pub fn new(nodes: usize, nf: usize) -> Self {
        Self::with_rms(nodes, nf, nf)
    }

    /// Empty accumulator, rms of the first `m2_fields` fields only.
    pub fn with_rms(nodes: usize, nf: usize, m2_fields: usize) -> Self {
        assert!(m2_fields <= nf);
        Self {
            nodes,
            nf,
            m2_fields,
            samples: 0,
            count: vec![0; nodes * nf],
            mean: vec![S::default(); nodes * nf],
            m2: vec![S::default(); nodes * m2_fields],
        }
    }

    /// Bytes held per node.
    pub fn bytes_per_node(nf: usize, m2_fields: usize) -> usize {
        nf * (4 + std::mem::size_of::<S>()) + m2_fields * std::mem::size_of::<S>()
    }

    /// Add one sample of every field (`fields[f][k]`).
    pub fn add(&mut self, fields: &[&[Real]]) {
        assert_eq!(fields.len(), self.nf);
        self.samples += 1;
        for (f, v) in fields.iter().enumerate() {
            assert_eq!(v.len(), self.nodes);
            let o = f * self.nodes;
            let rms = f < self.m2_fields;
            for (k, &x) in v.iter().enumerate() {
                if x.is_nan() {
                    continue;
                }
                let i = o + k;
                self.count[i] += 1;
                let m = self.mean[i].get();
                let d = x - m;
                let m = m + d / self.count[i] as Real;
                self.mean[i] = S::put(m);
                if rms {
                    self.m2[i] = S::put(self.m2[i].get() + d * (x - m));
                }
            }
        }
    }

    /// Wet-conditional mean of field `f` (NaN where never wet).
    pub fn mean(&self, f: usize) -> Vec<Real> {
        let o = f * self.nodes;
        (0..self.nodes)
            .map(|k| {
                if self.count[o + k] > 0 {
                    self.mean[o + k].get()
                } else {
                    Real::NAN
                }
            })
            .collect()
    }

    /// Root-mean-square deviation about the mean (population form), NaN where never wet.
    /// Only for the first `m2_fields` fields.
    pub fn rms(&self, f: usize) -> Vec<Real> {
        assert!(
            f < self.m2_fields,
            "rms of field {f}: only {} kept",
            self.m2_fields
        );
        let o = f * self.nodes;
        (0..self.nodes)
            .map(|k| {
                let n = self.count[o + k];
                if n > 0 {
                    (self.m2[o + k].get() / n as Real).max(0.0).sqrt()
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

/// The values of the wet slots (count > 0), in slot order.
struct Wet<'a, S> {
    values: &'a [S],
    count: &'a [u32],
}

impl<S: Store> Serialize for Wet<'_, S> {
    fn serialize<Se: Serializer>(&self, s: Se) -> Result<Se::Ok, Se::Error> {
        let wet = self.count.iter().filter(|&&c| c > 0).count();
        let mut seq = s.serialize_seq(Some(wet))?;
        for (v, _) in self.values.iter().zip(self.count).filter(|(_, &c)| c > 0) {
            seq.serialize_element(v)?;
        }
        seq.end()
    }
}

impl<S: Store> Serialize for Welford<S> {
    fn serialize<Se: Serializer>(&self, s: Se) -> Result<Se::Ok, Se::Error> {
        let mut st = s.serialize_struct("Welford", 7)?;
        st.serialize_field("nodes", &self.nodes)?;
        st.serialize_field("nf", &self.nf)?;
        st.serialize_field("m2_fields", &self.m2_fields)?;
        st.serialize_field("samples", &self.samples)?;
        st.serialize_field("count", &ZeroRuns(&self.count))?;
        let mean = Wet {
            values: &self.mean,
            count: &self.count,
        };
        st.serialize_field("mean", &mean)?;
        let m2 = Wet {
            values: &self.m2,
            count: &self.count[..self.m2.len()],
        };
        st.serialize_field("m2", &m2)?;
        st.end()
    }
}

/// Counts with their runs of zeros collapsed: alternately the length of a run of zeros and
/// the length of the run of non-zero counts that follows, then those counts. The slots of the
/// air above the water and of the ground under the beach lie in long runs of zeros.
struct ZeroRuns<'a>(&'a [u32]);

impl ZeroRuns<'_> {
    /// The encoded sequence.
    fn encode(&self) -> Vec<u32> {
        let c = self.0;
        let mut out = Vec::new();
        let mut i = 0;
        while i < c.len() {
            let z = c[i..].iter().take_while(|&&v| v == 0).count();
            i += z;
            let nz = c[i..].iter().take_while(|&&v| v != 0).count();
            out.push(z as u32);
            out.push(nz as u32);
            out.extend_from_slice(&c[i..i + nz]);
            i += nz;
        }
        out
    }

    /// The counts of `slots` slots back from [`Self::encode`]'s sequence.
    fn decode(runs: &[u32], slots: usize) -> Option<Vec<u32>> {
        let mut out = Vec::with_capacity(slots);
        let mut it = runs.iter();
        while let Some(&z) = it.next() {
            let nz = *it.next()? as usize;
            out.resize(out.len().checked_add(z as usize)?, 0);
            for _ in 0..nz {
                let &v = it.next()?;
                if v == 0 {
                    return None;
                }
                out.push(v);
            }
            if out.len() > slots {
                return None;
            }
        }
        out.resize(slots, 0);
        Some(out)
    }
}

impl Serialize for ZeroRuns<'_> {
    fn serialize<Se: Serializer>(&self, s: Se) -> Result<Se::Ok, Se::Error> {
        self.encode().serialize(s)
    }
}

/// [`Welford`] as serialised: the wet slots' values only.
#[derive(Deserialize)]
#[serde(bound = "")]
struct WelfordWire<S: Store> {
    nodes: usize,
    nf: usize,
    m2_fields: usize,
    samples: u64,
    count: Vec<u32>,
    mean: Vec<S>,
    m2: Vec<S>,
}

impl<'de, S: Store> Deserialize<'de> for Welford<S> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let mut w = WelfordWire::<S>::deserialize(d)?;
        let slots = w.nodes * w.nf;
        w.count = ZeroRuns::decode(&w.count, slots)
            .ok_or_else(|| D::Error::custom("accumulator: damaged counts"))?;
        let wet = |n: usize| w.count[..n].iter().filter(|&&c| c > 0).count();
        if w.m2_fields > w.nf
            || w.count.len() != slots
            || w.mean.len() != wet(slots)
            || w.m2.len() != wet(w.nodes * w.m2_fields)
        {
            return Err(D::Error::custom(
                "accumulator: counts and values do not match",
            ));
        }
        let expand = |values: &[S], count: &[u32]| -> Vec<S> {
            let mut it = values.iter();
            count
                .iter()
                .map(|&c| {
                    if c > 0 {
                        *it.next().expect("checked")
                    } else {
                        S::default()
                    }
                })
                .collect()
        };
        Ok(Self {
            mean: expand(&w.mean, &w.count),
            m2: expand(&w.m2, &w.count[..w.nodes * w.m2_fields]),
            nodes: w.nodes,
            nf: w.nf,
            m2_fields: w.m2_fields,
            samples: w.samples,
            count: w.count,
        })
    }
}

/// Phase bins of one period: bin k is centred on phase k/N (covers [(k − ½)/N, (k + ½)/N)),
/// so samples taken every T/N from the reference time fall on bin centres exactly.
///
/// A bin accumulates a chosen subset of the caller's fields (`fields`, indices into the
/// field list [`PhaseAverage::add`] is given), in f32, with the rms of the first
/// `m2_fields` of them: the phase files need U, V, p, ω, the coverage and the rms of U and V,
/// and 40 bins of every field on two grids would be most of a run's memory.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PhaseAverage {
    /// Period T (s).
    pub period: Real,
    /// Reference time t₀ (phase 0), s.
    pub reference_time: Real,
    /// Per accumulated field, its index in the fields given to [`PhaseAverage::add`].
    pub fields: Vec<usize>,
    /// One accumulator per bin (its field f is `fields[f]`).
    pub bins: Vec<Welford<f32>>,
}

impl PhaseAverage {
    /// `n_bins` bins of `nodes` nodes accumulating `fields`, with rms of the first
    /// `m2_fields` of them.
    pub fn new(
        period: Real,
        reference_time: Real,
        n_bins: usize,
        nodes: usize,
        fields: Vec<usize>,
        m2_fields: usize,
    ) -> Self {
        Self {
            period,
            reference_time,
            bins: vec![Welford::with_rms(nodes, fields.len(), m2_fields); n_bins],
            fields,
        }
    }

    /// The bin of time t.
    pub fn bin(&self, t: Real) -> usize {
        let n = self.bins.len();
        let phase = ((t - self.reference_time) / self.period).rem_euclid(1.0);
        ((phase * n as Real).round() as usize) % n
    }

    /// Add a sample at time t of every field (`fields[f][k]`; the accumulated ones are read).
    pub fn add(&mut self, t: Real, fields: &[&[Real]]) {
        let b = self.bin(t);
        let picked: Vec<&[Real]> = self.fields.iter().map(|&f| fields[f]).collect();
        self.bins[b].add(&picked);
    }

    /// Where field `f` (an index into the fields given to `add`) is accumulated.
    pub fn slot(&self, f: usize) -> Option<usize> {
        self.fields.iter().position(|&g| g == f)
    }

    /// Bin-centre times after the reference time, s.
    pub fn phase_times(&self) -> Vec<Real> {
        let n = self.bins.len() as Real;
        (0..self.bins.len())
            .map(|k| k as Real * self.period / n)
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A checkpoint's accumulator reads back equal, dry slots included, in both precisions.
    #[test]
    fn a_sparse_accumulator_round_trips() {
        let nodes = 7;
        let mut w = Welford::<f32>::with_rms(nodes, 3, 1);
        let nan = Real::NAN;
        let a = [nan, 1.0, 2.0, nan, nan, 5.0, nan];
        let b = [nan, nan, 0.5, 0.25, nan, nan, nan];
        let c = [1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0];
        w.add(&[&a, &b, &c]);
        w.add(&[&b, &a, &c]);
        let bytes = postcard::to_stdvec(&w).unwrap();
        let back: Welford<f32> = postcard::from_bytes(&bytes).unwrap();
        assert_eq!(back, w);
        let mut d = Welford::<f64>::new(nodes, 2);
        d.add(&[&a, &b]);
        let back: Welford<f64> = postcard::from_bytes(&postcard::to_stdvec(&d).unwrap()).unwrap();
        assert_eq!(back, d);
        // Never wet: nothing but the runs of zeros.
        let e = Welford::<f64>::new(1000, 2);
        assert!(postcard::to_stdvec(&e).unwrap().len() < 20);
    }

    #[test]
    fn zero_runs_decode_what_they_encode_and_refuse_damage() {
        for c in [
            vec![],
            vec![0, 0, 0],
            vec![3, 1, 0, 0, 2],
            vec![0, 5, 5, 0],
            vec![9],
        ] {
            let e = ZeroRuns(&c).encode();
            assert_eq!(ZeroRuns::decode(&e, c.len()).unwrap(), c, "{c:?}");
        }
        // A run past the slots, a zero among the non-zero counts, a truncated run.
        assert!(ZeroRuns::decode(&[5, 0], 3).is_none());
        assert!(ZeroRuns::decode(&[0, 2, 1, 0], 3).is_none());
        assert!(ZeroRuns::decode(&[0, 2, 1], 3).is_none());
    }
}
