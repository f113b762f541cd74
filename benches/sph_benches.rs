//! Criterion benchmarks: kernel evaluation, cell list and neighbour list builds, and one full
//! solver step of the dam break at ≈ 25k and ≈ 100k particles on 1 and 2 threads, with the
//! paper's settings and with settings comparable to PySPH's WCSPH scheme.
//!
//! `cargo bench --bench sph_benches` (add a filter, e.g. `-- step`, to run one group).
//! `-- pair_precision` asks whether an f32 pair loop would pay: the same pressure and
//! laminar-viscous pair sum over the same neighbour list in f64 and in f32.
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use sphflume::kernel::{Kernel, WendlandC2};
use sphflume::neighbours::{CellList, NeighbourList};
use sphflume::scene;
use sphflume::solver::Simulation;
use std::hint::black_box;
use std::time::Duration;

const DAM: &str = include_str!("../pipelines/dam_break.toml");

/// Σ for ≈ 25k (24,642) and ≈ 100k (98,568) fluid particles in the 1 m × 2 m column.
const SIZES: [(&str, f64); 2] = [("25k", 1.0 / 111.0), ("100k", 1.0 / 222.0)];

/// The dam break at spacing Σ with the paper's settings (h/Σ = 1.5, renormalised gradients,
/// XSPH, pressure smoothing, laminar viscosity) or PySPH-like ones (its dam_break_2d WCSPH:
/// h/Σ = 1.3, plain gradients, artificial viscosity α = 0.1, no XSPH or smoothing).
fn dam_sim(spacing: f64, kind: &str) -> Simulation {
    let mut sets = vec![format!("fluid.spacing={spacing}")];
    if kind == "pysph-like" {
        sets.push("physics.hdx=1.3".into());
        sets.push("physics.viscosity={model=\"artificial\",alpha=0.1}".into());
    }
    let mut r = scene::from_str("dam_break.toml", DAM, &sets).unwrap();
    if kind == "pysph-like" {
        r.scene.physics.renormalisation = None;
        r.scene.physics.xsph = None;
        r.scene.physics.pressure_smoothing = None;
    }
    let mut sim = Simulation::new(&r);
    // Let the column start to move so that the step is representative.
    for _ in 0..20 {
        sim.step().unwrap();
    }
    sim
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

fn bench_kernel(c: &mut Criterion) {
    let k = WendlandC2::new(0.015);
    let r: Vec<f64> = (0..10_000).map(|i| i as f64 * 3e-6).collect();
    let mut g = c.benchmark_group("kernel");
    g.throughput(Throughput::Elements(r.len() as u64));
    g.bench_function("wendland_c2_w_and_grad", |b| {
        b.iter(|| {
            r.iter()
                .map(|&x| k.w_and_dwdr_over_r(black_box(x)))
                .fold((0.0, 0.0), |a, v| (a.0 + v.0, a.1 + v.1))
        })
    });
    g.finish();
}

fn bench_neighbours(c: &mut Criterion) {
    let mut g = c.benchmark_group("neighbours");
    g.sample_size(20).measurement_time(Duration::from_secs(5));
    for (label, sp) in SIZES {
        let sim = dam_sim(sp, "paper");
        let pos = sim.ws.pos.clone();
        let n_fluid = sim.fluid.len();
        let k = WendlandC2::new(sim.set.h);
        g.throughput(Throughput::Elements(pos.len() as u64));
        for threads in [1, 2] {
            let p = pool(threads);
            let mut cells = CellList::default();
            g.bench_function(
                BenchmarkId::new(format!("cell_list_{label}"), threads),
                |b| p.install(|| b.iter(|| cells.build(black_box(&pos), k.support_radius()))),
            );
            cells.build(&pos, k.support_radius());
            let mut list = NeighbourList::default();
            g.bench_function(
                BenchmarkId::new(format!("neighbour_list_{label}"), threads),
                |b| p.install(|| b.iter(|| list.build(&k, &cells, black_box(&pos), n_fluid))),
            );
        }
    }
    g.finish();
}

fn bench_step(c: &mut Criterion) {
    let mut g = c.benchmark_group("step");
    g.sample_size(10).measurement_time(Duration::from_secs(8));
    for (label, sp) in SIZES {
        for kind in ["paper", "pysph-like"] {
            for threads in [1, 2] {
                let p = pool(threads);
                let mut sim = p.install(|| dam_sim(sp, kind));
                g.throughput(Throughput::Elements(sim.fluid.len() as u64));
                g.bench_function(
                    BenchmarkId::new(format!("dam_break_{label}_{kind}"), threads),
                    |b| p.install(|| b.iter(|| sim.step().unwrap())),
                );
            }
        }
    }
    g.finish();
}

/// One pair loop of the force pass's shape (Monaghan's symmetric pressure term and Morris'
/// laminar viscous term over a CSR neighbour list; per particle `acc`), for one float type.
macro_rules! pair_loop {
    ($name:ident, $t:ty) => {
        #[allow(clippy::too_many_arguments)]
        fn $name(
            offsets: &[Vec<u32>],
            js: &[Vec<u32>],
            dwr: &[Vec<$t>],
            pos: &[[$t; 2]],
            vel: &[[$t; 2]],
            p_r2: &[$t],
            rho: &[$t],
            mass: &[$t],
            nu: $t,
            acc: &mut [[$t; 2]],
        ) {
            use rayon::prelude::*;
            acc.par_chunks_mut(sphflume::neighbours::CHUNK)
                .enumerate()
                .for_each(|(c, out)| {
                    let (off, j, d) = (&offsets[c], &js[c], &dwr[c]);
                    for (a, o) in out.iter_mut().enumerate() {
                        let i = c * sphflume::neighbours::CHUNK + a;
                        let (xi, vi, pi, ri) = (pos[i], vel[i], p_r2[i], rho[i]);
                        let mut ai = [0.0 as $t; 2];
                        for k in off[a] as usize..off[a + 1] as usize {
                            let jj = j[k] as usize;
                            let x = [xi[0] - pos[jj][0], xi[1] - pos[jj][1]];
                            let g = [x[0] * d[k], x[1] * d[k]];
                            let r2 = x[0] * x[0] + x[1] * x[1];
                            let v = [vi[0] - vel[jj][0], vi[1] - vel[jj][1]];
                            let coef = mass[jj] * (pi + p_r2[jj]);
                            let visc = mass[jj] * 4.0 * nu * (x[0] * g[0] + x[1] * g[1])
                                / ((ri + rho[jj]) * (r2 + 1e-4));
                            ai[0] += -coef * g[0] + visc * v[0];
                            ai[1] += -coef * g[1] + visc * v[1];
                        }
                        *o = ai;
                    }
                });
        }
    };
}
pair_loop!(pairs_f64, f64);
pair_loop!(pairs_f32, f32);

fn bench_pair_precision(c: &mut Criterion) {
    let mut g = c.benchmark_group("pair_precision");
    g.sample_size(20).measurement_time(Duration::from_secs(5));
    let sim = dam_sim(SIZES[1].1, "paper");
    let ws = &sim.ws;
    let n = sim.fluid.len();
    let k = WendlandC2::new(sim.set.h);
    let mut cells = CellList::default();
    cells.build(&ws.pos, k.support_radius());
    let mut list = NeighbourList::default();
    list.build(&k, &cells, &ws.pos, n);
    let offsets: Vec<Vec<u32>> = list.chunks.iter().map(|c| c.offsets.clone()).collect();
    let js: Vec<Vec<u32>> = list.chunks.iter().map(|c| c.j.clone()).collect();
    let d64: Vec<Vec<f64>> = list.chunks.iter().map(|c| c.dwr.clone()).collect();
    let d32: Vec<Vec<f32>> = d64
        .iter()
        .map(|v| v.iter().map(|&x| x as f32).collect())
        .collect();
    let p_r2 = &ws.p_r2;
    let v2 = |v: &[[f64; 2]]| -> Vec<[f32; 2]> {
        v.iter().map(|a| [a[0] as f32, a[1] as f32]).collect()
    };
    let v1 = |v: &[f64]| -> Vec<f32> { v.iter().map(|&a| a as f32).collect() };
    // The same arrays rounded to f32 (the dam break's positions lie within 4 m of 0).
    let (pos32, vel32) = (v2(&ws.pos), v2(&ws.vel_visc));
    let (p32, rho32, m32) = (v1(p_r2), v1(&ws.rho), v1(&ws.mass));
    g.throughput(Throughput::Elements(list.num_pairs() as u64));
    for threads in [1, 2] {
        let p = pool(threads);
        let mut a64 = vec![[0.0f64; 2]; n];
        let mut a32 = vec![[0.0f32; 2]; n];
        let run64 = |a: &mut [[f64; 2]]| {
            pairs_f64(
                &offsets,
                &js,
                &d64,
                &ws.pos,
                &ws.vel_visc,
                p_r2,
                &ws.rho,
                &ws.mass,
                1e-6,
                a,
            )
        };
        g.bench_function(BenchmarkId::new("f64", threads), |b| {
            p.install(|| b.iter(|| run64(&mut a64)))
        });
        g.bench_function(BenchmarkId::new("f32", threads), |b| {
            p.install(|| {
                b.iter(|| {
                    pairs_f32(
                        &offsets, &js, &d32, &pos32, &vel32, &p32, &rho32, &m32, 1e-6, &mut a32,
                    )
                })
            })
        });
        // The f32 sum's error relative to the largest f64 acceleration, from one call of
        // each outside the timing (so that it is there whichever benchmarks a filter keeps).
        p.install(|| {
            run64(&mut a64);
            pairs_f32(
                &offsets, &js, &d32, &pos32, &vel32, &p32, &rho32, &m32, 1e-6, &mut a32,
            );
        });
        let amax = a64.iter().map(|a| a[0].hypot(a[1])).fold(0.0, f64::max);
        let err = a64
            .iter()
            .zip(&a32)
            .map(|(a, b)| (a[0] - b[0] as f64).hypot(a[1] - b[1] as f64))
            .fold(0.0, f64::max);
        println!(
            "pair_precision/{threads}: f32 error {:.2e} of max |a| {amax:.3e}",
            err / amax
        );
    }
    g.finish();
}

criterion_group!(
    benches,
    bench_kernel,
    bench_neighbours,
    bench_step,
    bench_pair_precision
);
criterion_main!(benches);
