//! Write the interpolation benchmark's input: n × n particles on a ±0.25Σ jittered lattice
//! over the unit square carrying the Taylor–Green-like cell u = sin 2πx cos 2πz,
//! w = −cos 2πx sin 2πz (ω = −4π sin 2πx sin 2πz), as CSV (x, z, u, w, mass, rho).
//!
//! usage: cargo run --release --example tg_particles -- N OUT.csv
use std::io::Write;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let n: usize = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(316);
    let out = args.get(2).cloned().unwrap_or_else(|| "tg.csv".into());
    let (pos, u, w) = sphflume::analysis::bench_field::taylor_green(n, 0.25, 7);
    let dx = 1.0 / n as f64;
    let mut f = std::io::BufWriter::new(std::fs::File::create(&out).expect("create output"));
    writeln!(f, "x,z,u,w,mass,rho").unwrap();
    for k in 0..pos.len() {
        writeln!(
            f,
            "{:.17e},{:.17e},{:.17e},{:.17e},{:.17e},1000",
            pos[k][0],
            pos[k][1],
            u[k],
            w[k],
            1000.0 * dx * dx
        )
        .unwrap();
    }
    eprintln!("{} particles, Σ = {dx} m → {out}", pos.len());
}
