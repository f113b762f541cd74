//! The scene file (TOML) as serde structs. Every field states its unit and default;
//! `docs/scene_schema.md` is the user-facing copy of these comments.
//!
//! An absent optional table means the term is off: no arrays, no pass, no cost.

use crate::kernel::KernelKind;
use crate::real::{Real, Vec2};
use serde::{Deserialize, Serialize};

/// A whole scene file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// `[scene]`: name and description.
    pub scene: SceneMeta,
    /// `[fluid]`: material, spacing and the initial fluid blocks.
    pub fluid: Fluid,
    /// `[[walls]]`: ghost-particle walls as polylines.
    #[serde(default)]
    pub walls: Vec<Wall>,
    /// `[domain]`: the box particles must stay in.
    pub domain: Domain,
    /// `[physics]`: numerical model and switchable terms.
    #[serde(default)]
    pub physics: Physics,
    /// `[time]`: span and time-step control.
    pub time: Time,
    /// `[output]`: what is written and how often.
    #[serde(default)]
    pub output: Output,
    /// `[guard]`: limits that stop an unstable run.
    #[serde(default)]
    pub guard: Guard,
    /// `[analysis]`: online Eulerian analysis inside the run (see `docs/analysis_schema.md`).
    pub analysis: Option<super::analysis::AnalysisSpec>,
    /// `[report]`: where the wave-flume report reads its sections and its surface reach.
    /// Absent: the report has no section items.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub report: Option<Report>,
}

/// `[report]`: the places of a flume study the report (`sphflume report`) is read at.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Report {
    /// Measuring sections x (m), the first the one whose time-mean vorticity the report
    /// reads (the Fig. 7 verticals 1–10 cm onshore of it); wave gauges at these x give the
    /// crest-height table and the η(t) figure.
    pub sections: Vec<Real>,
    /// The reach [x0, x1] (m) along which the report reads the surface line's Uₛ and
    /// deceleration peaks and the ω extremes below it.
    pub reach: [Real; 2],
}

/// `[scene]`
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneMeta {
    /// Short identifier used in file names and reports.
    pub name: String,
    /// Free text. Default: empty.
    #[serde(default)]
    pub description: String,
    /// `[scene.axes]`: what x and z are measured from (the axis metadata of every output).
    #[serde(default)]
    pub axes: Axes,
}

/// `[scene.axes]`: the frame of the coordinates, as the outputs label them.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axes {
    /// Where x = 0 lies, as a noun phrase ("the paddle"): x is labelled "distance from …".
    /// Default: unlabelled ("x (horizontal)").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x_origin: Option<String>,
    /// What z = 0 is. Default `none`.
    #[serde(default)]
    pub datum: Datum,
}

/// The vertical datum z = 0 of a scene.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Datum {
    /// The still-water level of a flume or basin (CF `height_above_mean_sea_level`).
    StillWater,
    /// The floor of a tank (CF `height`: above the lower boundary).
    Floor,
    /// Not declared: z is labelled "z (vertical, up)" with no standard name.
    #[default]
    None,
}

/// `[fluid]`
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fluid {
    /// Initial particle spacing Σ (m). Required, > 0.
    pub spacing: Real,
    /// Reference density ρ0 (kg/m³). Default 1000.
    #[serde(default = "default_rho0")]
    pub rho0: Real,
    /// Artificial speed of sound c in p − p0 = c²(ρ − ρ0) (m/s). Required, > 0.
    pub sound_speed: Real,
    /// Background pressure p0 (Pa). Default 0 (free surface at p = 0).
    #[serde(default)]
    pub background_pressure: Real,
    /// Gravity vector (m/s²). Default [0, −9.81].
    #[serde(default = "default_gravity")]
    pub gravity: Vec2,
    /// Laminar kinematic viscosity ν (m²/s), used when `physics.viscosity.model = "laminar"`.
    /// Default 1e-6 (water at 20 °C).
    #[serde(default = "default_nu")]
    pub kinematic_viscosity: Real,
    /// Largest flow speed expected (m/s), for the Mach check against `guard.max_mach`.
    /// Default √(2 g H) with H the height of the tallest block (the dam-break front speed scale).
    #[serde(default)]
    pub expected_velocity: Option<Real>,
    /// Initial fluid regions, filled on a square lattice of spacing Σ offset by Σ/2 from the edges.
    pub blocks: Vec<Block>,
    /// Analytic initial velocity field (Taylor–Green, standing wave). Absent: at rest.
    #[serde(default)]
    pub initial: Option<super::initial::InitialField>,
}

/// One rectangular block of fluid, `[[fluid.blocks]]`.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Block {
    /// Lower-left corner (m).
    pub min: Vec2,
    /// Upper-right corner (m).
    pub max: Vec2,
    /// Initial pressure: hydrostatic below the block's top (`true`, default) or p0 everywhere.
    #[serde(default = "yes")]
    pub hydrostatic: bool,
    /// Drop the lattice points behind a wall or closer than Σ/2 to one (`true`), so a
    /// rectangle can fill the water over a sloping beach. Default false: every point must
    /// then lie on the fluid side.
    #[serde(default)]
    pub clip: bool,
}

/// Velocity boundary condition imposed through the ghost velocity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum WallCondition {
    /// v_ghost = 2 v_wall − v (Dirichlet on both components).
    #[default]
    NoSlip,
    /// Normal component mirrored, tangential kept.
    FreeSlip,
}

/// A wall polyline, `[[walls]]`. The fluid lies on the **left** of the direction of travel
/// along `points` (so a tank is listed top-left, bottom-left, bottom-right, top-right).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wall {
    /// Name used in messages. Default: "wall <index>".
    #[serde(default)]
    pub name: Option<String>,
    /// Vertices (m), at least 2.
    pub points: Vec<Vec2>,
    /// Velocity condition. Default "no-slip".
    #[serde(default)]
    pub condition: WallCondition,
    /// Prescribed rigid translation. Absent: the wall is fixed.
    #[serde(default)]
    pub motion: Option<Motion>,
    /// Log-law wall friction (a wall function), e.g. `friction = {}` for a smooth wall or
    /// `friction = { roughness = 0.002 }`; needs `condition = "free-slip"` (the ghosts then
    /// carry no shear and the wall stress is the log law's). Absent: none.
    #[serde(default)]
    pub friction: Option<Friction>,
}

/// `[[walls]] friction`: the wall shear stress of the log law,
/// u_t/u_τ = (1/κ) ln(y_p/y0), y0 = ν/(9 u_τ) + k_s/30, from the tangential velocity u_t of
/// the first particle row (distance below Σ, its log-law point y_p = Σ/2), applied to that row
/// as a force ρ u_τ² per unit wall length; with k-ε the row's k = u_τ²/√C_μ and
/// ε = u_τ³/(κ y_p). y0 = ν/(9 u_τ) is the smooth wall (B = ln 9/κ = 5.36), k_s/30
/// Nikuradse's sand roughness; their sum is the usual smooth-to-rough blend.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Default)]
#[serde(deny_unknown_fields)]
pub struct Friction {
    /// Nikuradse's equivalent sand roughness k_s (m). Default 0 (smooth).
    #[serde(default)]
    pub roughness: Real,
}

/// Prescribed wall motion: rigid translation X(t).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(tag = "law", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Motion {
    /// X(t) = r(t) · amplitude · sin(2π t/period + phase), with the half-cosine ramp
    /// r(t) = (1 − cos(π t/ramp))/2 for t < ramp, 1 afterwards.
    Sinusoid {
        /// Displacement amplitude vector (m).
        amplitude: Vec2,
        /// Period (s), > 0.
        period: Real,
        /// Phase (rad). Default 0.
        #[serde(default)]
        phase: Real,
        /// Ramp duration (s). Default 0 (no ramp).
        #[serde(default)]
        ramp: Real,
    },
    /// A piston wavemaker for a regular wave of height `wave_height` and `period` in `depth`:
    /// X(t) = r(t) · (S/2) · direction · sin(2π t/period), with the stroke S from Biesel's
    /// first-order transfer function and the wavenumber from the linear dispersion relation
    /// (`boundary::wavemaker`); the half-cosine ramp lasts `ramp_periods` periods.
    Piston {
        /// Target wave height H (m), > 0.
        wave_height: Real,
        /// Wave period T (s), > 0.
        period: Real,
        /// Still-water depth at the paddle d (m), > 0.
        depth: Real,
        /// Ramp length in periods. Default 3.
        #[serde(default = "default_ramp_periods")]
        ramp_periods: Real,
        /// Unit direction of the stroke. Default [1, 0].
        #[serde(default = "default_direction")]
        direction: Vec2,
        /// Add Madsen's (1971) second-order paddle motion against the spurious free second
        /// harmonic. Default false (the paper's first-order paddle).
        #[serde(default)]
        second_order: bool,
    },
}

fn default_ramp_periods() -> Real {
    3.0
}
fn default_direction() -> Vec2 {
    [1.0, 0.0]
}

/// `[domain]`: particles outside this box stop the run.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Domain {
    /// Lower-left corner (m).
    pub min: Vec2,
    /// Upper-right corner (m).
    pub max: Vec2,
    /// Periodic axes `[x, z]`: the domain's extent along a periodic axis is the period, and
    /// the fluid must fill it on a lattice that closes across the seam. Default none.
    #[serde(default)]
    pub periodic: [bool; 2],
}

/// The default h/Σ of a scene and of an analysis without one: De Padova et al. (2018) run 1.5.
pub const HDX_DEFAULT: Real = 1.5;
/// The h/Σ a scene may set. De Padova et al. (2018, §4) prefer h/Σ ≥ 1.2, after which a
/// lattice's kernel sums are accurate; at 3 a particle has π(2h/Σ)² ≈ 113 neighbours, four
/// times the paper's 28.
pub const HDX_RANGE: [Real; 2] = [1.2, 3.0];
/// The h/Σ an analysis may interpolate with: wider than a scene's, since another code's
/// particles come with their own (PySPH's examples use 1.0–1.3, smoothed fields up to 4).
pub const ANALYSIS_HDX_RANGE: [Real; 2] = [1.0, 4.0];

/// `[physics]`
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Physics {
    /// Smoothing kernel. Default "wendland-c2" (support 2h).
    #[serde(default)]
    pub kernel: KernelKind,
    /// h/Σ, smoothing length over particle spacing. Default [`HDX_DEFAULT`] (the paper's
    /// 1.5); allowed [`HDX_RANGE`].
    #[serde(default = "default_hdx")]
    pub hdx: Real,
    /// First-order kernel-gradient renormalisation (Sibilla 2015) in continuity and the
    /// viscous term. Absent: plain kernel gradients everywhere.
    #[serde(default)]
    pub renormalisation: Option<Renormalisation>,
    /// XSPH velocity smoothing (Eq. 3). Absent: particles move with their own velocity.
    #[serde(default)]
    pub xsph: Option<Xsph>,
    /// Smoothing of p − p_hydrostatic. Absent: off.
    #[serde(default)]
    pub pressure_smoothing: Option<PressureSmoothing>,
    /// Viscous term. Absent: inviscid.
    #[serde(default)]
    pub viscosity: Option<Viscosity>,
    /// k-ε turbulence (Eq. 2). Absent: off, and no k, ε or ν_T is allocated.
    #[serde(default)]
    pub turbulence: Option<Turbulence>,
    /// Particle shifting (Lind et al. 2012). Absent: off (the paper's scheme).
    #[serde(default)]
    pub shifting: Option<Shifting>,
    /// δ-SPH density diffusion (Molteni & Colagrossi 2009, Fourtakas et al. 2019). Absent:
    /// off (the paper's scheme, which smooths the pressure instead).
    #[serde(default)]
    pub density_diffusion: Option<DensityDiffusion>,
    /// Damping zones (sponge layers) that absorb waves. Default none.
    #[serde(default)]
    pub damping: Vec<DampingZone>,
}

/// `physics.damping[]`: v ← v exp(−rate s² Δt), s from 0 at `start` to 1 at `end` along
/// their join (see `physics::damping`).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DampingZone {
    /// Where damping begins (m).
    pub start: Vec2,
    /// Where it reaches `rate` (m); the zone goes on beyond.
    pub end: Vec2,
    /// Relaxation rate β at `end` (1/s), > 0.
    pub rate: Real,
}

/// `physics.density_diffusion`: Dρ/Dt += δ h c0 Σ ψ_ij x_ji·∇W/|x|² V_j
/// (see `physics::diffusion`).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DensityDiffusion {
    /// δ, 0–1. Default 0.1 (Molteni & Colagrossi; DualSPHysics).
    #[serde(default = "default_delta")]
    pub delta: Real,
}

fn default_delta() -> Real {
    0.1
}

/// `physics.shifting`: δr = −A h |v| Δt ∇C after each step (see `physics::shifting`).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Shifting {
    /// A, 0–6. Default 2 (Lind et al.).
    #[serde(default = "default_shift_a")]
    pub coefficient: Real,
    /// Kernel sum below which a particle is free surface and not shifted, 0.5–1. Default 0.9.
    #[serde(default = "default_shift_sum")]
    pub min_kernel_sum: Real,
}

fn default_shift_a() -> Real {
    2.0
}
fn default_shift_sum() -> Real {
    0.9
}

impl Default for Physics {
    fn default() -> Self {
        Self {
            kernel: KernelKind::default(),
            hdx: default_hdx(),
            renormalisation: None,
            xsph: None,
            pressure_smoothing: None,
            viscosity: None,
            turbulence: None,
            shifting: None,
            density_diffusion: None,
            damping: Vec::new(),
        }
    }
}

/// `physics.turbulence`: the standard k-ε model (Launder & Spalding 1974) in the SPH form of
/// the paper's Eq. 2; see `docs/notes.md` for the discretisation, floors and walls.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Turbulence {
    /// The model: "k-epsilon" (the only one).
    pub model: TurbulenceModel,
    /// Initial k (m²/s²) of every particle. Default 1e-6.
    #[serde(default = "default_k0")]
    pub k0: Real,
    /// Initial ε (m²/s³). Default 1e-6 (with k0: ν_T = 9e-8 m²/s, below molecular ν).
    #[serde(default = "default_eps0")]
    pub eps0: Real,
    /// Floor of k (m²/s²). Default 1e-10.
    #[serde(default = "default_k_min")]
    pub k_min: Real,
    /// Floor of ε (m²/s³). Default 1e-10.
    #[serde(default = "default_eps_min")]
    pub eps_min: Real,
    /// Production from the strain rate, P = 2 ν_T S:S ("strain", the standard model and the
    /// paper's) or from the rotation rate, P = ν_T ω² ("vorticity", after Mayer & Madsen
    /// 2000: no production in irrotational, near-potential waves before breaking).
    #[serde(default)]
    pub production: Production,
    /// The velocity gradient the production and the limiter read: "particle" (each
    /// particle's own SPH gradient, the paper's) or "filtered" (that gradient averaged over
    /// the particle's fluid neighbours with the kernel's weights, Shepard-normalised). The
    /// particle-scale gradient carries the lattice's velocity noise, which an eddy-viscosity
    /// closure would read as mean shear (docs/turbulence.md).
    #[serde(default)]
    pub strain: StrainScale,
    /// Width of the "filtered" strain's filter (m), with `strain = "filtered"`. The kernel
    /// average is applied n = round((width / 2h)²) times (at least once): the variances of
    /// repeated averages add, so n passes widen one pass by √n. Default 2h, one pass. A
    /// width fixed in metres keeps the filter's physical scale as Σ changes.
    #[serde(default)]
    pub filter_width: Option<Real>,
    /// C_μ. Default 0.09.
    #[serde(default = "default_c_mu")]
    pub c_mu: Real,
    /// σ_k. Default 1.0.
    #[serde(default = "default_sigma_k")]
    pub sigma_k: Real,
    /// σ_ε. Default 1.3.
    #[serde(default = "default_sigma_eps")]
    pub sigma_eps: Real,
    /// C_ε1. Default 1.44.
    #[serde(default = "default_c_eps1")]
    pub c_eps1: Real,
    /// C_ε2. Default 1.92.
    #[serde(default = "default_c_eps2")]
    pub c_eps2: Real,
    /// Eddy-viscosity limiter of Larsen & Fuhrman (2018), e.g. `limiter = {}`. Absent: none
    /// (the paper's standard model).
    #[serde(default)]
    pub limiter: Option<Limiter>,
    /// Bound on the turbulence length scale l = C_μ^¾ k^{3/2}/ε by the distance to the
    /// nearest wall, e.g. `length_bound = {}`. Absent: none (the paper's standard model).
    #[serde(default)]
    pub length_bound: Option<LengthBound>,
}

/// `physics.turbulence.length_bound`: l ≤ κ (y + z0), y the particle's distance to the
/// nearest wall (at least Σ/2), imposed as ε ≥ C_μ^¾ k^{3/2}/(κ (y + z0)) after each update.
/// κ y is the length scale of the equilibrium log layer (k = u_τ²/√C_μ, ε = u_τ³/(κ y)), so
/// the bound lets a wall layer be what the log law says and stops l growing past the flow's
/// own size; it is the wall term of the "triangular" algebraic length of GOTM (Umlauf &
/// Burchard 2005), without its free-surface term.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LengthBound {
    /// κ, von Kármán's constant. Default 0.41.
    #[serde(default = "default_kappa")]
    pub kappa: Real,
    /// z0 (m), the roughness length added to y (a smooth or rough bed's virtual origin).
    /// Default 0.
    #[serde(default)]
    pub z0: Real,
}

fn default_kappa() -> Real {
    0.41
}

/// `physics.turbulence.limiter`: ν_T = k/ω̃ with ω = ε/(C_μ k) and
/// ω̃ = max(ω, λ1 √(p0/C_μ), λ2 (C_ε2 − 1)/(C_ε1 − 1) (p0/p_Ω) ω), p0 = 2 S:S, p_Ω = 2 Ω:Ω
/// (see `physics::turbulence`).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Limiter {
    /// λ1 of the stress limiter (Wilcox 2006). Default 0.875; 0 switches it off.
    #[serde(default = "default_lambda1")]
    pub lambda1: Real,
    /// λ2 of the potential-flow limiter. Default 0.05 (Larsen & Fuhrman's value); 0 switches
    /// it off.
    #[serde(default = "default_lambda2")]
    pub lambda2: Real,
}

fn default_lambda1() -> Real {
    0.875
}
fn default_lambda2() -> Real {
    0.05
}

/// `physics.turbulence.model`
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TurbulenceModel {
    /// Standard k-ε.
    KEpsilon,
}

/// `physics.turbulence.production`
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Production {
    /// P = 2 ν_T S:S.
    #[default]
    Strain,
    /// P = ν_T ω² (limiter against over-production under potential waves).
    Vorticity,
}

/// `physics.turbulence.strain`
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum StrainScale {
    /// Each particle's own velocity gradient.
    #[default]
    Particle,
    /// The gradient averaged over the kernel support (one Shepard filter).
    Filtered,
}

fn default_k0() -> Real {
    1e-6
}
fn default_eps0() -> Real {
    1e-6
}
fn default_k_min() -> Real {
    1e-10
}
fn default_eps_min() -> Real {
    1e-10
}
fn default_c_mu() -> Real {
    0.09
}
fn default_sigma_k() -> Real {
    1.0
}
fn default_sigma_eps() -> Real {
    1.3
}
fn default_c_eps1() -> Real {
    1.44
}
fn default_c_eps2() -> Real {
    1.92
}

/// `physics.renormalisation`
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Renormalisation {
    /// Where the smallest eigenvalue of (the symmetric part of) the 2×2 moment matrix
    /// B = Σ V (x_j − x_i) ⊗ ∇W falls below this, the particle uses the plain gradient: near the
    /// free surface and in thin jets B is nearly singular along one direction and its inverse
    /// amplifies noise there. Default 0.5 (B = I in the bulk, ≈ diag(0.5, 0.5) at a flat free
    /// surface). Allowed 0.01–0.9.
    #[serde(default = "default_min_eigenvalue")]
    pub min_eigenvalue: Real,
    /// Renormalise the continuity equation's gradient too (the paper's "everywhere apart from
    /// the pressure gradient"). `false` keeps the plain gradient there: Dρ/Dt is then the
    /// time derivative of the summation density, so a particle arrangement that compacts at
    /// the particle scale raises ρ and the pressure pushes it apart again; the renormalised
    /// divergence is blind to that and a long flume run loses water level (docs/notes.md).
    #[serde(default = "yes")]
    pub continuity: bool,
}

/// `physics.xsph`
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Xsph {
    /// φ in v^X = φ Σ V_j v_j Ŵ_ij + (1 − φ) v (Eq. 3; Ŵ Shepard-normalised). Allowed 0–0.5.
    pub phi: Real,
}

/// `physics.pressure_smoothing`
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PressureSmoothing {
    /// Apply every this many steps (≥ 1). Default 20.
    #[serde(default = "default_every")]
    pub every: u32,
    /// Elevation of the hydrostatic reference surface z_ref (m) in p_h = ρ0 g (z_ref − z).
    /// Default: the top of the highest fluid block.
    #[serde(default)]
    pub reference_level: Option<Real>,
}

/// `physics.viscosity`
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(tag = "model", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Viscosity {
    /// ν∇²v in the Morris et al. (1997) form with `fluid.kinematic_viscosity`.
    Laminar,
    /// Monaghan (1992) artificial viscosity Π_ij = −α c μ_ij / ρ̄ (approaching pairs only).
    Artificial {
        /// α, dimensionless, 0–1. Typical 0.01–0.1.
        alpha: Real,
        /// Act on approaching pairs only (v_ij·x_ij < 0), as Monaghan's form does. Default
        /// true; false applies the same term to every pair, a linear viscosity α h c / 8 in
        /// 2D (the standing wave's verification compares both).
        #[serde(default = "yes", skip_serializing_if = "is_true")]
        approaching_only: bool,
    },
}

/// `[time]`
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Time {
    /// End time (s), > 0.
    pub end: Real,
    /// Acoustic CFL number C in Δt ≤ C h/(c + |v|max). Default 0.4. Allowed (0, 1.5].
    #[serde(default = "default_cfl")]
    pub cfl: Real,
    /// Viscous coefficient in Δt ≤ C_ν h²/ν. Default 0.125 (Morris et al. 1997).
    #[serde(default = "default_visc_coef")]
    pub viscous_coefficient: Real,
    /// Force coefficient in Δt ≤ C_f √(h/|a|max). Default 0.25 (Monaghan 1992).
    #[serde(default = "default_force_coef")]
    pub force_coefficient: Real,
    /// Stop after this many steps (smoke tests). Default: no limit.
    #[serde(default)]
    pub max_steps: Option<u64>,
    /// Reorder fluid particles by cell every this many steps (memory locality). Default 50.
    #[serde(default = "default_reorder")]
    pub reorder_every: u32,
    /// Time integrator. Default "two-stage" (the paper's).
    #[serde(default)]
    pub integrator: Integrator,
    /// One neighbour search per two-stage step: stage 1 searches within 2h plus a skin that
    /// covers the half drift, stage 2 moves the same ghosts with their sources and
    /// re-evaluates the kernel on the same pairs. Default false (a search per stage). Not
    /// with periodic axes.
    #[serde(default)]
    pub one_search: bool,
}

/// Time integrator, both drift–kick–drift (see `docs/notes.md`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum Integrator {
    /// The paper's two-stage scheme: the first half drift uses Dρ/Dt and the XSPH velocity
    /// evaluated afresh at (xⁿ, vⁿ): two neighbour searches per step.
    #[default]
    TwoStage,
    /// Leapfrog: the first half drift reuses the rates of the previous step's second half
    /// (evaluated at its midpoint with vⁿ); one neighbour search and one force evaluation per step.
    Leapfrog,
}

/// `[output]`
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// Interval between frames (s), > 0. Default 0.05.
    #[serde(default = "default_interval")]
    pub interval: Real,
    /// Write `particles.h5`. Default true.
    #[serde(default = "yes")]
    pub hdf5: bool,
    /// Write `vtk/frame_*.vtu` and `particles.pvd`. Default true.
    #[serde(default = "yes")]
    pub vtk: bool,
    /// Record diagnostics every step rather than per frame (front tracking). Default false.
    #[serde(default)]
    pub diagnostics_every_step: bool,
}

impl Default for Output {
    fn default() -> Self {
        Self {
            interval: default_interval(),
            hdf5: true,
            vtk: true,
            diagnostics_every_step: false,
        }
    }
}

/// `[guard]`
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Guard {
    /// Largest allowed |v|/c. Default 0.1 (Monaghan's 1 % density-variation bound).
    #[serde(default = "default_max_mach")]
    pub max_mach: Real,
    /// Allowed band of ρ/ρ0. Default [0.8, 1.2].
    #[serde(default = "default_density_band")]
    pub density_band: [Real; 2],
}

impl Default for Guard {
    fn default() -> Self {
        Self {
            max_mach: default_max_mach(),
            density_band: default_density_band(),
        }
    }
}

fn yes() -> bool {
    true
}
fn is_true(b: &bool) -> bool {
    *b
}
fn default_rho0() -> Real {
    1000.0
}
fn default_gravity() -> Vec2 {
    [0.0, -9.81]
}
fn default_nu() -> Real {
    1.0e-6
}
fn default_hdx() -> Real {
    HDX_DEFAULT
}
fn default_min_eigenvalue() -> Real {
    0.5
}
fn default_every() -> u32 {
    20
}
fn default_cfl() -> Real {
    0.4
}
fn default_visc_coef() -> Real {
    0.125
}
fn default_force_coef() -> Real {
    0.25
}
fn default_reorder() -> u32 {
    50
}
fn default_interval() -> Real {
    0.05
}
fn default_max_mach() -> Real {
    0.1
}
fn default_density_band() -> [Real; 2] {
    [0.8, 1.2]
}
