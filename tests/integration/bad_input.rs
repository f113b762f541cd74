//! Bad input, everywhere: a table of malformed and out-of-range scene files, particle files
//! (CSV, HDF5, VTU) and analysis files, each run through the binary into an output directory
//! that already holds results. Every case must exit with code 2, name the file, the field and
//! what is allowed, and leave the directory exactly as it was.
use std::path::{Path, PathBuf};
use std::process::Command;

const DAM: &str = include_str!("../../pipelines/dam_break.toml");

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_sphflume"))
}

/// What a case feeds the binary.
enum Input {
    /// Scene text, run with `run FILE --out OUT`.
    Scene(String),
    /// Particle file bytes (name decides the reader), run with `interpolate`.
    Particles(&'static str, Vec<u8>),
    /// Analysis TOML, run with `analyze FILE --input particles.h5 --out OUT`.
    Analysis(String),
    /// Command-line arguments; `OUT` stands for the output directory.
    Args(&'static [&'static str]),
}

struct Case {
    name: &'static str,
    input: Input,
    /// Every one of these must appear in the message.
    expect: &'static [&'static str],
}

fn dam(from: &str, to: &str) -> Input {
    assert!(DAM.contains(from), "{from}");
    Input::Scene(DAM.replace(from, to))
}

const CSV_HEAD: &str = "x,z,u,w,rho,mass\n";

fn csv(rows: &str) -> Input {
    Input::Particles("particles.csv", format!("{CSV_HEAD}{rows}").into_bytes())
}

/// A small ASCII `.vtu` with three points; `arrays` are the PointData arrays (name, values).
fn vtu(points: &str, arrays: &[(&str, &str, usize)]) -> Vec<u8> {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\">\n<UnstructuredGrid>\n<Piece NumberOfPoints=\"3\" NumberOfCells=\"0\">\n<PointData>\n",
    );
    for (name, values, nc) in arrays {
        s += &format!(
            "<DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"{nc}\" format=\"ascii\">{values}</DataArray>\n"
        );
    }
    s += &format!("</PointData>\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">{points}</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\"></DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\"></DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\"></DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    s.into_bytes()
}

const PTS: &str = "0 0 0 0.1 0 0 0 0.1 0";
const VEL: (&str, &str, usize) = ("velocity", "0 0 0 0 0 0 0 0 0", 3);
const RHO: (&str, &str, usize) = ("rho", "1000 1000 1000", 1);
const MASS: (&str, &str, usize) = ("mass", "10 10 10", 1);

/// A valid particles.h5 of one frame (a one-step dam break), made once per test run.
fn valid_h5(dir: &Path) -> PathBuf {
    let out = dir.join("h5run");
    let st = bin()
        .args(["-q", "run", "pipelines/dam_break.toml", "--out"])
        .arg(&out)
        .args(["--set", "time.max_steps=1", "--set", "fluid.spacing=0.1"])
        .args(["--set", "fluid.sound_speed=70", "--set", "output.vtk=false"])
        .status()
        .unwrap();
    assert!(st.success());
    out.join("particles.h5")
}

/// Copy of `src` with the last frame's dataset `name` replaced by `values` (or removed): the
/// frame `interpolate` reads.
fn h5_edit(src: &Path, dst: &Path, name: &str, values: Option<Vec<f64>>) {
    std::fs::copy(src, dst).unwrap();
    let f = hdf5::File::open_rw(dst).unwrap();
    let g = f.group("frames/000001").unwrap();
    g.unlink(name).unwrap();
    if let Some(v) = values {
        g.new_dataset_builder()
            .with_data(v.as_slice())
            .create(name)
            .unwrap();
    }
}

fn cases(h5: &Path, scratch: &Path) -> Vec<Case> {
    let n = sphflume::snapshot::Hdf5Reader::open(h5)
        .unwrap()
        .read(1)
        .unwrap()
        .x
        .len();
    let h5_case = |file: &str, name: &str, values: Option<Vec<f64>>| {
        let p = scratch.join(file);
        h5_edit(h5, &p, name, values);
        Input::Particles("particles.h5", std::fs::read(&p).unwrap())
    };
    let whole = std::fs::read(h5).unwrap();
    let analysis = |extra: &str| {
        Input::Analysis(format!(
            "[analysis]\n{extra}\n[[analysis.grids]]\nname = \"tank\"\nx = [0.0, 4.0]\nz = [0.0, 2.2]\nspacing = 0.1\n"
        ))
    };
    vec![
        // Scene files.
        Case {
            name: "scene: unknown key",
            input: dam("[physics]", "[physics]\nsmoothing_lenght = 1.0"),
            expect: &["bad.toml", "physics.smoothing_lenght", "unknown field", "expected one of"],
        },
        Case {
            name: "scene: wrong type",
            input: dam("spacing = 0.05 ", "spacing = \"fine\" "),
            expect: &["bad.toml", "fluid.spacing", "expected f64"],
        },
        Case {
            name: "scene: TOML syntax",
            input: dam("[physics]", "[physics"),
            expect: &["bad.toml", "line"],
        },
        Case {
            name: "scene: negative spacing",
            input: dam("spacing = 0.05 ", "spacing = -0.05 "),
            expect: &["bad.toml", "fluid.spacing = -0.05", "> 0"],
        },
        Case {
            name: "scene: h/Σ below 1.2",
            input: dam("hdx = 1.5", "hdx = 1.1"),
            expect: &["bad.toml", "physics.hdx = 1.1", "1.2 to 3.0", "h/Σ ≥ 1.2"],
        },
        Case {
            name: "scene: δ-SPH coefficient out of range",
            input: dam(
                "density_diffusion = { delta = 0.1 }",
                "density_diffusion = { delta = 2.0 }",
            ),
            expect: &["bad.toml", "physics.density_diffusion.delta = 2", "0 to 1"],
        },
        Case {
            name: "scene: k-ε limiter coefficient out of range",
            input: dam(
                "[physics]",
                "[physics]\nturbulence = { model = \"k-epsilon\", limiter = { lambda2 = -0.5 } }",
            ),
            expect: &[
                "bad.toml",
                "physics.turbulence.limiter.lambda2 = -0.5",
                "0 to 10",
            ],
        },
        Case {
            name: "scene: damping zone with no length and a negative rate",
            input: dam(
                "[physics]",
                "[physics]\ndamping = [{ start = [1.0, 0.0], end = [1.0, 0.0], rate = -1.0 }]",
            ),
            expect: &[
                "bad.toml",
                "physics.damping[0].rate = -1",
                "> 0",
                "physics.damping[0].end",
                "a point other than start",
            ],
        },
        Case {
            name: "scene: c too low for the expected velocity",
            input: dam("sound_speed = 250.0", "sound_speed = 30.0"),
            expect: &["bad.toml", "fluid.sound_speed = 30", "≥ 62.6", "guard.max_mach"],
        },
        Case {
            name: "scene: walls not closing the domain",
            input: dam(
                "points = [[0.0, 8.0], [0.0, 0.0], [4.0, 0.0], [4.0, 8.0]]",
                "points = [[0.0, 4.0], [0.0, 0.0], [4.0, 0.0]]",
            ),
            expect: &["bad.toml", "fluid.blocks[0]", "no wall", "close the fluid"],
        },
        Case {
            name: "scene: fluid outside the tank",
            input: dam("max = [1.0, 2.0]", "max = [1.0, 2.0]\n[[fluid.blocks]]\nmin = [4.1, 0.0]\nmax = [4.4, 1.0]"),
            expect: &["bad.toml", "fluid.blocks[1]", "behind or on a wall", "fluid side"],
        },
        Case {
            name: "scene: fluid outside the domain",
            input: dam("max = [1.0, 2.0]", "max = [1.0, 9.0]"),
            expect: &["bad.toml", "fluid.blocks[0]", "inside [domain]"],
        },
        Case {
            name: "scene: zero output interval",
            input: dam("interval = 0.05", "interval = 0.0"),
            expect: &["bad.toml", "output.interval = 0", "> 0"],
        },
        Case {
            name: "scene: zero averaging periods",
            input: Input::Scene(format!(
                "{DAM}\n[analysis]\n[analysis.average]\nperiod = 0.1\nstart = 0.0\nperiods = 0\n[[analysis.grids]]\nname = \"g\"\nx = [0.0, 1.0]\nz = [0.0, 1.0]\nspacing = 0.1\n"
            )),
            expect: &["bad.toml", "analysis.average.periods = 0", "≥ 1"],
        },
        Case {
            name: "run: --resume without a checkpoint",
            input: Input::Args(&["run", "--resume", "OUT"]),
            expect: &["checkpoint.bin", "allowed: a directory left by an interrupted"],
        },
        Case {
            name: "run: zero --checkpoint-every",
            input: Input::Args(&["run", "--out", "OUT", "--checkpoint-every=0"]),
            expect: &["--checkpoint-every = 0", "allowed a positive number"],
        },
        Case {
            name: "run: --set of an unknown key",
            input: Input::Args(&["run", "--out", "OUT", "--set", "fluid.spacng=0.1"]),
            expect: &["spacng", "unknown field"],
        },
        // Particle CSV.
        Case {
            name: "csv: missing column",
            input: Input::Particles("particles.csv", b"x,u,w,rho,mass\n0,0,0,1000,1\n".to_vec()),
            expect: &["particles.csv", "column for z", "found columns x, u, w, rho, mass"],
        },
        Case {
            name: "csv: NaN value",
            input: csv("0,0,nan,0,1000,1\n"),
            expect: &["particles.csv", "particle 0, u", "finite number", "NaN"],
        },
        Case {
            name: "csv: truncated file",
            input: csv("0,0,0,0,1000,1\n0.1,0"),
            expect: &["particles.csv", "line 3", "expected 6 fields"],
        },
        Case {
            name: "csv: empty file",
            input: Input::Particles("particles.csv", Vec::new()),
            expect: &["particles.csv", "header", "empty file"],
        },
        Case {
            name: "csv: header only",
            input: csv(""),
            expect: &["particles.csv", "at least one particle", "found none"],
        },
        Case {
            name: "csv: mismatched row length",
            input: csv("0,0,0,0,1000,1\n0.1,0,0,0,1000,1,7\n"),
            expect: &["particles.csv", "line 3", "expected 6 fields"],
        },
        Case {
            name: "csv: non-positive mass",
            input: csv("0,0,0,0,1000,-1\n"),
            expect: &["particles.csv", "particle 0", "volume", "> 0"],
        },
        // Particle HDF5.
        Case {
            name: "h5: empty file",
            input: Input::Particles("particles.h5", Vec::new()),
            expect: &["particles.h5", "expected a sphflume particles.h5"],
        },
        Case {
            name: "h5: truncated file",
            input: Input::Particles("particles.h5", whole[..whole.len() / 2].to_vec()),
            expect: &["particles.h5"],
        },
        Case {
            name: "h5: missing dataset",
            input: h5_case("nomass.h5", "rho", None),
            expect: &["particles.h5", "frames/000001/rho"],
        },
        Case {
            name: "h5: mismatched lengths",
            input: h5_case("short.h5", "z", Some(vec![0.5; n - 1])),
            expect: &["particles.h5", "frames/000001/z", "values (as x)"],
        },
        Case {
            name: "h5: NaN value",
            input: h5_case("nan.h5", "u", Some(vec![f64::NAN; n])),
            expect: &["particles.h5", "particle 0, u", "finite number"],
        },
        // Particle VTU.
        Case {
            name: "vtu: empty file",
            input: Input::Particles("particles.vtu", Vec::new()),
            expect: &["particles.vtu", "VTK XML .vtu"],
        },
        Case {
            name: "vtu: truncated file",
            input: Input::Particles("particles.vtu", vtu(PTS, &[VEL, RHO, MASS])[..300].to_vec()),
            expect: &["particles.vtu", "VTK XML .vtu"],
        },
        Case {
            name: "vtu: missing column",
            input: Input::Particles("particles.vtu", vtu(PTS, &[VEL, RHO])),
            expect: &["particles.vtu", "mass", "--spacing"],
        },
        Case {
            name: "vtu: mismatched lengths",
            input: Input::Particles(
                "particles.vtu",
                vtu(PTS, &[VEL, ("rho", "1000 1000", 1), MASS]),
            ),
            expect: &["particles.vtu", "PointData 'rho'", "3 values"],
        },
        Case {
            name: "vtu: NaN value",
            input: Input::Particles(
                "particles.vtu",
                vtu(PTS, &[VEL, ("rho", "1000 NaN 1000", 1), MASS]),
            ),
            expect: &["particles.vtu", "particle 1", "finite"],
        },
        // Analysis files.
        Case {
            name: "analysis: grid outside the data",
            input: Input::Analysis(
                "[analysis]\n[[analysis.grids]]\nname = \"far\"\nx = [10.0, 12.0]\nz = [0.0, 1.0]\nspacing = 0.1\n".into(),
            ),
            expect: &["analysis.toml", "analysis.grids 'far'", "holds no particle", "allowed"],
        },
        Case {
            name: "analysis: zero periods",
            input: analysis("[analysis.average]\nperiod = 0.2\nstart = 0.0\nperiods = 0"),
            expect: &["analysis.toml", "analysis.average.periods = 0", "≥ 1"],
        },
        Case {
            name: "analysis: negative grid spacing",
            input: Input::Analysis(
                "[analysis]\n[[analysis.grids]]\nname = \"g\"\nx = [0.0, 1.0]\nz = [0.0, 1.0]\nspacing = -0.1\n".into(),
            ),
            expect: &["analysis.toml", "spacing", "> 0"],
        },
        Case {
            name: "analysis: unknown key",
            input: analysis("methd = \"shepard\""),
            expect: &["analysis.toml", "methd", "unknown field"],
        },
        Case {
            name: "analysis: input file missing",
            input: Input::Analysis(
                "[input]\npath = \"no/such/particles.h5\"\n[analysis]\n[[analysis.grids]]\nname = \"g\"\nx = [0.0, 1.0]\nz = [0.0, 1.0]\nspacing = 0.1\n".into(),
            ),
            expect: &["no/such/particles.h5"],
        },
    ]
}

/// Every file under `d` with its bytes.
fn snapshot(d: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut v = Vec::new();
    for e in std::fs::read_dir(d).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            v.extend(snapshot(&p));
        } else {
            v.push((p.clone(), std::fs::read(&p).unwrap()));
        }
    }
    v.sort();
    v
}

#[test]
fn test_every_bad_input_exits_2_with_a_clear_message_and_loses_nothing() {
    let base = tempfile::tempdir().unwrap();
    let h5 = valid_h5(base.path());
    let scratch = base.path().join("scratch");
    std::fs::create_dir_all(&scratch).unwrap();
    let all = cases(&h5, &scratch);
    let mut failures = Vec::new();
    for (k, case) in all.iter().enumerate() {
        let dir = base.path().join(format!("case{k:02}"));
        let out = dir.join("out");
        // Results of an earlier run that a failed command must not touch.
        std::fs::create_dir_all(out.join("analysis")).unwrap();
        for f in [
            "resolved.toml",
            "particles.h5",
            "diagnostics.csv",
            "one.nc",
            "analysis/mean_tank.nc",
        ] {
            std::fs::write(out.join(f), format!("earlier result {f}")).unwrap();
        }
        let before = snapshot(&out);
        let mut cmd = bin();
        match &case.input {
            Input::Args(_) => {}
            Input::Scene(text) => {
                let p = dir.join("bad.toml");
                std::fs::write(&p, text).unwrap();
                cmd.arg("run").arg(&p).arg("--out").arg(&out);
            }
            Input::Particles(name, bytes) => {
                let p = dir.join(name);
                std::fs::write(&p, bytes).unwrap();
                cmd.args(["interpolate", "--input"])
                    .arg(&p)
                    .args(["--grid", "0,1,0.1,0,1,0.1", "--out"])
                    .arg(out.join("one.nc"));
            }
            Input::Analysis(text) => {
                let p = dir.join("analysis.toml");
                std::fs::write(&p, text).unwrap();
                cmd.arg("analyze")
                    .arg(&p)
                    .arg("--input")
                    .arg(&h5)
                    .arg("--out")
                    .arg(out.join("analysis"));
                if text.contains("[input]") {
                    // The file's own input path is the bad input here.
                    cmd = bin();
                    cmd.arg("analyze")
                        .arg(&p)
                        .arg("--out")
                        .arg(out.join("analysis"));
                }
            }
        }
        if let Input::Args(args) = &case.input {
            for a in *args {
                if *a == "OUT" {
                    cmd.arg(&out);
                } else {
                    cmd.arg(a);
                }
            }
        }
        let res = cmd.output().unwrap();
        let err = String::from_utf8_lossy(&res.stderr).to_string();
        let missing: Vec<&&str> = case.expect.iter().filter(|e| !err.contains(**e)).collect();
        let after = snapshot(&out);
        println!(
            "{:<44} exit {:?}: {}",
            case.name,
            res.status.code(),
            // The message without log lines, on one line (what the closing note quotes).
            err.lines()
                .filter(|l| !l.contains(" INFO ") && !l.trim().is_empty())
                .map(str::trim)
                .collect::<Vec<_>>()
                .join(" ")
        );
        if res.status.code() != Some(2) || !missing.is_empty() || before != after {
            failures.push(format!(
                "{}: exit {:?}, missing {missing:?}, outputs unchanged: {}\n{err}",
                case.name,
                res.status.code(),
                before == after
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        all.len(),
        failures.join("\n")
    );
    assert!(all.len() >= 30);
}
