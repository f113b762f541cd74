//! Time the interpolation stages on the benchmark field (profiling aid).
//! usage: cargo run --release --example interp_profile -- N [first-order]
use sphflume::analysis::bench_field::taylor_green;
use sphflume::analysis::grid::Grid;
use sphflume::analysis::interp::{Backend, Interpolator, Method, Settings};
use sphflume::kernel::KernelKind;
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(1000);
    let method = if args.iter().any(|a| a == "first-order") {
        Method::FirstOrder
    } else {
        Method::Shepard
    };
    let (pos, u, w) = taylor_green(n, 0.25, 7);
    let dx = 1.0 / n as f64;
    let vol = vec![dx * dx; pos.len()];
    let grid = Grid::new("g", [0.0, 1.0], [0.0, 1.0], dx, dx);
    let set = Settings {
        kernel: KernelKind::WendlandC2,
        h: 1.5 * dx,
        method,
        coverage_min: 0.1,
        gradients: false,
    };
    for _ in 0..3 {
        let t0 = Instant::now();
        let it = Interpolator::new(set, &pos, &vol, None, &[&u, &w], false);
        let t1 = Instant::now();
        let s = it.on_grid(&grid, Backend::Cells);
        let t2 = Instant::now();
        println!(
            "prepare {:.3} s, scatter {:.3} s ({} nodes, u[0] = {:.3})",
            (t1 - t0).as_secs_f64(),
            (t2 - t1).as_secs_f64(),
            s.coverage.len(),
            s.values[0]
        );
    }
}
