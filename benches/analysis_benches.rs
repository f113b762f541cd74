//! Interpolation benchmarks: particles → grid at spacing Σ (Taylor–Green cell on a ±0.25Σ
//! jittered lattice, h = 1.5Σ), Shepard and first order, cell gather and kiddo, 1 and 2
//! threads, for ~24k, 100k and 1M particles. Throughput in grid nodes/s.
//!
//! `cargo bench --bench analysis_benches`; results in BENCHMARKS.md.
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use sphflume::analysis::bench_field::taylor_green;
use sphflume::analysis::grid::Grid;
use sphflume::analysis::interp::{Backend, Interpolator, Method, Settings};
use sphflume::kernel::KernelKind;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("interpolate");
    g.sample_size(10);
    for n in [155usize, 316, 1000] {
        let (pos, u, w) = taylor_green(n, 0.25, 7);
        let dx = 1.0 / n as f64;
        let vol = vec![dx * dx; pos.len()];
        let grid = Grid::new("g", [0.0, 1.0], [0.0, 1.0], dx, dx);
        for threads in [1usize, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            for (mname, method) in [
                ("shepard", Method::Shepard),
                ("first-order", Method::FirstOrder),
            ] {
                for (bname, backend) in [("cells", Backend::Cells), ("kiddo", Backend::Kiddo)] {
                    if n == 1000 && backend == Backend::Kiddo && threads == 1 {
                        continue; // the slowest corner: its 2-thread figure tells the story
                    }
                    let set = Settings {
                        kernel: KernelKind::WendlandC2,
                        h: 1.5 * dx,
                        method,
                        coverage_min: 0.1,
                        gradients: method == Method::FirstOrder,
                    };
                    g.throughput(Throughput::Elements(grid.len() as u64));
                    let id = BenchmarkId::new(format!("{mname}/{bname}/{threads}t"), pos.len());
                    g.bench_with_input(id, &(), |b, _| {
                        b.iter(|| {
                            pool.install(|| {
                                let it = Interpolator::new(
                                    set,
                                    &pos,
                                    &vol,
                                    None,
                                    &[&u, &w],
                                    backend == Backend::Kiddo,
                                );
                                it.on_grid(&grid, backend)
                            })
                        })
                    });
                }
            }
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
