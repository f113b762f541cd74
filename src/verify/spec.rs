//! `verification/<case>/case.toml`: what a case runs at each tier and the checks applied to
//! what it measures. The tolerances live here, next to the case's README that says where each
//! comes from, not in the code that measures.
use crate::real::Real;
use serde::Deserialize;

/// One case file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseSpec {
    /// `[case]`.
    pub case: CaseMeta,
    /// `[tiers]`: the resolutions run at each tier.
    pub tiers: Tiers,
    /// `[[check]]`: one range per measured value.
    #[serde(default)]
    pub check: Vec<Check>,
    /// `[[trend]]`: the error must shrink from the coarsest to the finest resolution.
    #[serde(default)]
    pub trend: Vec<Trend>,
}

/// `[case]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaseMeta {
    /// Case name (the folder's).
    pub name: String,
    /// One line on what it checks.
    pub description: String,
    /// What a resolution number means ("a/Σ", "particles per wavelength", …).
    pub resolution: String,
    /// The measured value plotted on the speed–accuracy front (an error, ≥ 0 or signed).
    #[serde(default)]
    pub error_metric: Option<String>,
}

/// `[tiers]`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tiers {
    /// Resolutions of the quick tier (CI).
    pub quick: Vec<Real>,
    /// Resolutions of the full tier (release gate).
    pub full: Vec<Real>,
}

/// Which runs of a tier a check gates.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum At {
    /// Every resolution.
    #[default]
    All,
    /// Only the finest resolution of the full tier (the release resolution), in whichever
    /// tier runs it: a converged-accuracy criterion is judged there; coarser runs report it.
    Finest,
}

/// `[[check]]`: `min ≤ value ≤ max`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Check {
    /// Criterion id, e.g. "DB-2" (each case's README lists its criteria).
    pub id: String,
    /// Key of the measured value.
    pub metric: String,
    /// Lower bound (absent: −∞).
    #[serde(default)]
    pub min: Option<Real>,
    /// Upper bound (absent: +∞).
    #[serde(default)]
    pub max: Option<Real>,
    /// Where the tolerance comes from.
    pub basis: String,
    /// Which runs it gates.
    #[serde(default)]
    pub at: At,
    /// Gate only the run at this resolution (a criterion stated at one resolution).
    #[serde(default)]
    pub resolution: Option<Real>,
    /// Gate only the runs that measure the value (hard cases: some runs are required stable).
    #[serde(default)]
    pub optional: bool,
    /// A criterion the shipped scheme is known to miss, with the experiment that explains
    /// the miss. The check is still evaluated and reported as a failure; it does not fail
    /// the tier, but passing it does (the mark is then stale, and so is the explanation), so
    /// a known failure cannot outlive its cause unseen.
    #[serde(default)]
    pub known_failure: Option<KnownFailure>,
}

/// `known_failure = { why = "…", at = [20], max = 0.07 }`: where the check fails, and how far.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct KnownFailure {
    /// The measured miss and the experiment that explains it (a document section).
    pub why: String,
    /// The resolutions it fails at.
    pub at: Vec<Real>,
    /// The known miss's band: a value outside the check's bounds is a known failure only
    /// inside [min, max] (absent: the check's own bound on that side). The case files set
    /// the band's far edge a quarter of the measured miss beyond the measured value, so
    /// that a miss that grows fails as any other failure does.
    #[serde(default)]
    pub min: Option<Real>,
    /// Upper edge of the band.
    #[serde(default)]
    pub max: Option<Real>,
}

impl Check {
    /// Whether the check gates the run at `resolution` (`finest`: the full tier's finest).
    pub fn gates(&self, resolution: Real, finest: Real) -> bool {
        (self.at != At::Finest || resolution == finest)
            && self.resolution.is_none_or(|r| r == resolution)
    }
    /// The mark, where the check is a known failure at `resolution`.
    pub fn known_at(&self, resolution: Real) -> Option<&KnownFailure> {
        self.known_failure
            .as_ref()
            .filter(|k| k.at.contains(&resolution))
    }
}

impl KnownFailure {
    /// Whether `value` lies in the known miss's band (the check's bounds where it sets none).
    pub fn holds(&self, value: Real, check: &Check) -> bool {
        let (lo, hi) = (self.min.or(check.min), self.max.or(check.max));
        value.is_finite() && lo.is_none_or(|lo| value >= lo) && hi.is_none_or(|hi| value <= hi)
    }
}

/// `[[trend]]`: |metric| shrinks from each resolution of the tier to the next, and over the
/// whole range at least at `min_order` where one is given.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Trend {
    /// Criterion id.
    pub id: String,
    /// Key of the measured value.
    pub metric: String,
    /// Why it must shrink.
    pub basis: String,
    /// Least observed order p = ln(e_coarsest/e_finest)/ln(n_finest/n_coarsest).
    #[serde(default)]
    pub min_order: Option<Real>,
    /// What shrinks: the metric itself (an error against a reference, the default) or its
    /// change from one resolution to the next (a quantity without an exact value, converging
    /// to its own limit; needs three resolutions).
    #[serde(default)]
    pub kind: TrendKind,
}

/// What a trend asks to shrink with resolution.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TrendKind {
    /// |metric|, an error.
    #[default]
    Error,
    /// |metric at one resolution − metric at the next|.
    SelfConvergence,
}

impl Trend {
    /// Resolutions the trend needs.
    pub fn runs_needed(&self) -> usize {
        match self.kind {
            TrendKind::Error => 2,
            TrendKind::SelfConvergence => 3,
        }
    }
}

impl CaseSpec {
    /// Parse an embedded case file (a broken one is a build defect: the test suite parses all).
    pub fn parse(name: &str, text: &str) -> Self {
        toml::from_str(text).unwrap_or_else(|e| panic!("verification/{name}/case.toml: {e}"))
    }

    /// Resolutions of `tier`.
    pub fn resolutions(&self, tier: super::Tier) -> &[Real] {
        match tier {
            super::Tier::Quick => &self.tiers.quick,
            super::Tier::Full => &self.tiers.full,
        }
    }
}
