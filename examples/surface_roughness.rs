//! How rough a particle surface is at the analysis's scale: the ½-coverage contour of a run's
//! frames over the flat bed against two synthetic particle arrangements of an Airy wave of the
//! same amplitude and length at the same Σ (layers that follow the surface, and a fixed lattice
//! cut by η). Per case: the contour's rms departure from a cubic fit of σ = 0.3 m, and the rms
//! difference of θ at the default fit (σ = 3h) and at that wide fit (docs/analysis_schema.md).
//! usage: cargo run --release --example surface_roughness -- RUN/vtk FRAME.vtu [FRAME.vtu …]
use sphflume::analysis::cloud::{read_vtu, VolumeRule};
use sphflume::analysis::grid::Grid;
use sphflume::analysis::interp::{Backend, Interpolator, Method, Settings};
use sphflume::analysis::surface;
use sphflume::kernel::KernelKind;
use std::f64::consts::PI;

/// The reference scene's spacing (m) and the flat-bed reach read (m).
const SIGMA: f64 = 0.02;
const REACH: [f64; 2] = [2.5, 6.5];

/// xorshift64*: a fixed-seed jitter.
struct Rng(u64);
impl Rng {
    fn sym(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let u = (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64;
        2.0 * u - 1.0
    }
}

/// (contour departure from the wide fit, θ(3h) − θ(wide)) rms over the reach.
fn roughness(pos: &[[f64; 2]], vol: &[f64]) -> (f64, f64) {
    let h = 1.5 * SIGMA;
    let set = Settings {
        kernel: KernelKind::WendlandC2,
        h,
        method: Method::FirstOrder,
        coverage_min: 0.1,
        gradients: false,
    };
    let zero = vec![0.0; pos.len()];
    let it = Interpolator::new(set, pos, vol, None, &[&zero, &zero], true);
    let g = Grid::new(
        "s",
        [REACH[0] - 0.5, REACH[1] + 0.5],
        [-0.2, 0.15],
        0.005,
        0.005,
    );
    let lines = surface::contours(&g, &it.on_grid(&g, Backend::Cells).coverage, 0.5);
    let main = surface::main_surface(&lines).expect("a surface");
    let (s, raw) = surface::resample(&main, 0.005);
    let (xr, zr): (Vec<f64>, Vec<f64>) = raw.iter().map(|p| (p[0], p[1])).unzip();
    let fit = |sigma: f64| {
        let (xv, xs) = surface::local_fit(&s, &xr, sigma, 3);
        let (zv, zs) = surface::local_fit(&s, &zr, sigma, 3);
        let th: Vec<f64> = xs.iter().zip(&zs).map(|(a, b)| b.atan2(*a)).collect();
        (xv, zv, th)
    };
    let (xd, _, td) = fit(3.0 * h);
    let (_, zw, tw) = fit(0.3);
    let (mut ez, mut et, mut n) = (0.0, 0.0, 0.0);
    for k in (0..s.len()).filter(|&k| (REACH[0]..=REACH[1]).contains(&xd[k])) {
        ez += (zr[k] - zw[k]).powi(2);
        et += (td[k] - tw[k]).powi(2);
        n += 1.0;
    }
    ((ez / n).sqrt(), (et / n).sqrt())
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let dir = std::path::PathBuf::from(args.first().expect("usage: RUN/vtk FRAME.vtu …"));
    let rule = VolumeRule {
        spacing: Some(SIGMA),
    };
    for f in &args[1..] {
        let c = read_vtu(&dir.join(f), rule).expect("a readable frame");
        let (z, t) = roughness(&c.pos, &c.vol);
        println!("{f}: contour {:.3} Σ, θ {t:.4} rad", z / SIGMA);
    }
    // The flume's wave: a = 0.05 m, L = 4.85 m in d = 0.8 m.
    let (a, k, d) = (0.05, 2.0 * PI / 4.85, 0.8);
    let eta = |x: f64| a * (k * x).cos();
    let (nx, nz) = ((10.0 / SIGMA) as usize, (d / SIGMA).round() as usize);
    for seed in [5u64, 11] {
        let mut rng = Rng(seed);
        let (mut cut, mut layers, mut vl) = (Vec::new(), Vec::new(), Vec::new());
        for i in 0..nx {
            let xc = (i as f64 + 0.5) * SIGMA;
            let stretch = (d + eta(xc)) / d;
            for j in 0..nz + 5 {
                let zc = -d + (j as f64 + 0.5) * SIGMA;
                if zc < eta(xc) {
                    cut.push([xc + 0.2 * SIGMA * rng.sym(), zc + 0.2 * SIGMA * rng.sym()]);
                }
                if j < nz {
                    let z = -d + (j as f64 + 0.5 + 0.2 * rng.sym()) * SIGMA * stretch;
                    layers.push([xc + 0.2 * SIGMA * rng.sym(), z]);
                    vl.push(SIGMA * SIGMA * stretch);
                }
            }
        }
        let (z, t) = roughness(&layers, &vl);
        println!(
            "layers, seed {seed}: contour {:.3} Σ, θ {t:.4} rad",
            z / SIGMA
        );
        let (z, t) = roughness(&cut, &vec![SIGMA * SIGMA; cut.len()]);
        println!(
            "cut lattice, seed {seed}: contour {:.3} Σ, θ {t:.4} rad",
            z / SIGMA
        );
    }
}
