//! `report.json`, `report.md` and the figures of a suite run.
use super::{Suite, Tier};
use crate::output::figures::{xy_plot, Series};
use crate::real::Real;
use serde::Serialize;
use std::path::Path;

/// Write the report of `suite` into `dir` (figures under `dir/figures/`).
pub fn write_report(dir: &Path, tier: Tier, suite: &Suite) -> std::io::Result<()> {
    std::fs::create_dir_all(dir.join("figures"))?;
    let pass = suite.pass();
    #[derive(Serialize)]
    struct Trend<'a> {
        case: &'a str,
        metric: &'a super::Metric,
    }
    #[derive(Serialize)]
    struct Report<'a> {
        sphflume: &'a str,
        git_revision: &'a str,
        tier: Tier,
        pass: bool,
        overrides: &'a [String],
        not_evaluated: &'a [(String, String)],
        results: &'a [super::CaseResult],
        trends: Vec<Trend<'a>>,
    }
    let rev = env!("SPHFLUME_GIT_REV");
    let json = serde_json::to_string_pretty(&Report {
        sphflume: crate::VERSION,
        git_revision: rev,
        tier,
        pass,
        overrides: &suite.sets,
        not_evaluated: &suite.not_evaluated,
        results: &suite.results,
        trends: suite
            .trends
            .iter()
            .map(|(c, m)| Trend { case: c, metric: m })
            .collect(),
    })
    .expect("serialisable");
    crate::durable::write_atomic(&dir.join("report.json"), json.as_bytes())?;

    let mut figs = Vec::new();
    for (case, f) in &suite.figures {
        let stem = format!("{case}_{}", f.stem);
        let axes = [f.axes[0].as_str(), f.axes[1].as_str()];
        xy_plot(&dir.join("figures").join(&stem), &f.title, axes, &f.series)
            .map_err(std::io::Error::other)?;
        figs.push((case.clone(), stem));
    }
    // The speed–accuracy front: log10 |error| against log10 resolution and log10 wall time.
    let mut by_res: Vec<Series> = Vec::new();
    let mut by_wall: Vec<Series> = Vec::new();
    let mut cases: Vec<&str> = suite.front.iter().map(|f| f.0.as_str()).collect();
    cases.dedup();
    for case in &cases {
        let pts: Vec<_> = suite
            .front
            .iter()
            .filter(|f| f.0 == *case && f.3.is_finite() && f.3 != 0.0)
            .collect();
        if pts.is_empty() {
            continue;
        }
        let label = format!("{case}: {}", pts[0].4);
        let line = pts.len() > 1;
        by_res.push((
            label.clone(),
            pts.iter()
                .map(|f| (f.1.log10(), f.3.abs().log10()))
                .collect(),
            !line,
        ));
        by_wall.push((
            label,
            pts.iter()
                .map(|f| (f.2.max(1e-3).log10(), f.3.abs().log10()))
                .collect(),
            !line,
        ));
    }
    xy_plot(
        &dir.join("figures").join("speed_accuracy_resolution"),
        "Error against resolution (each case's headline error)",
        ["log10 resolution (case units)", "log10 |error|"],
        &by_res,
    )
    .map_err(std::io::Error::other)?;
    xy_plot(
        &dir.join("figures").join("speed_accuracy_wall"),
        "Error against wall time on this machine",
        ["log10 wall time (s)", "log10 |error|"],
        &by_wall,
    )
    .map_err(std::io::Error::other)?;

    let known = suite.known_failures();
    let mut md = format!(
        "# sphflume verification report\n\n{} · git {rev} · tier {tier:?} · **{}**{}\n\n",
        crate::VERSION,
        if pass { "PASS" } else { "FAIL" },
        match known.len() {
            0 => String::new(),
            n => format!(" · {n} known failures of the shipped scheme (below)"),
        }
    );
    md += "Criteria and their sources: each case's `verification/<case>/README.md` and \
           `case.toml`; ids as listed there.\n\n";
    md += &if suite.sets.is_empty() {
        "Scenes as shipped: no `--set` overrides.\n\n".to_string()
    } else {
        format!(
            "**Overrides** (`--set`, applied to every case's scenes after the case's own \
             settings, the variants' included; theory values a case computes from its own \
             constants may not follow them; the known-failure marks, which describe the \
             shipped scheme, do not apply): {}\n\n",
            suite
                .sets
                .iter()
                .map(|s| format!("`{s}`"))
                .collect::<Vec<_>>()
                .join(", ")
        )
    };
    if !suite.not_evaluated.is_empty() {
        md += "Not evaluated in this tier (the full tier gates them):\n";
        for (case, what) in &suite.not_evaluated {
            md += &format!("- {case}: {what}\n");
        }
        md += "\n";
    }
    if !known.is_empty() {
        md += "**Known failures.** The shipped scheme misses these criteria; each case file \
               names the experiment that explains the miss. They are reported as failures and \
               do not fail the tier; passing one does (its mark is then stale).\n\n\
               | case | resolution | id | metric | value | allowed | why |\n|---|---|---|---|---|---|---|\n";
        for (case, res, m) in &known {
            md += &format!(
                "| {case} | {res} | {} | {} | {} | {} | {} |\n",
                m.id,
                m.name,
                fmt_value(m.value),
                m.allowed(),
                m.known_failure.as_deref().unwrap_or("").replace('|', "/")
            );
        }
        md += "\n";
    }
    md += "| case | resolution | particles | steps | wall s | runs |\n|---|---|---|---|---|---|\n";
    for r in &suite.results {
        let failed = r.metrics.iter().filter(|m| !m.acceptable()).count();
        let known = r.metrics.iter().filter(|m| !m.pass).count() - failed;
        md += &format!(
            "| {} | {} | {} | {} | {:.1} | {} |\n",
            r.case,
            r.resolution,
            r.particles,
            r.steps,
            r.wall_seconds,
            match (&r.error, failed) {
                (Some(_), _) => "FAIL (stopped)".to_string(),
                (None, 0) if known == 0 => "pass".to_string(),
                (None, 0) => format!("pass ({known} known failures)"),
                (None, n) => format!("FAIL ({n} checks)"),
            }
        );
    }
    for (i, r) in suite.results.iter().enumerate() {
        let first = i == 0 || suite.results[i - 1].case != r.case;
        let last = suite.results.get(i + 1).is_none_or(|n| n.case != r.case);
        if first {
            md += &format!("\n## {}\n", r.case);
        }
        md += &format!(
            "\n### {} — {} particles, {} steps, {:.1} s\n\n",
            r.resolution, r.particles, r.steps, r.wall_seconds
        );
        if let Some(n) = &r.note {
            md += &format!("{}\n\n", n.replace('\n', " "));
        }
        if let Some(e) = &r.error {
            md += &format!("**Run stopped:** {}\n\n", e.replace('|', "/"));
        }
        md += "| id | metric | value | allowed | unit | basis | pass |\n|---|---|---|---|---|---|---|\n";
        let trends = suite.trends.iter().filter(|(c, _)| last && *c == r.case);
        for m in r.metrics.iter().chain(trends.map(|(_, m)| m)) {
            md += &format!(
                "| {} | {} | {} | {} | {} | {} | {} |\n",
                m.id,
                m.name,
                fmt_value(m.value),
                m.allowed(),
                m.unit,
                m.basis.replace('|', "/"),
                match m.verdict() {
                    "pass" => "pass".to_string(),
                    v => format!("**{v}**"),
                }
            );
        }
        let mine: Vec<_> = figs.iter().filter(|(c, _)| *c == r.case).collect();
        if last && !mine.is_empty() {
            md += "\nFigures: ";
            md += &mine
                .iter()
                .map(|(_, s)| format!("[{s}](figures/{s}.svg)"))
                .collect::<Vec<_>>()
                .join(", ");
            md += "\n";
        }
    }
    md += "\n## Speed against error\n\n![error against resolution](figures/speed_accuracy_resolution.svg)\n\n![error against wall time](figures/speed_accuracy_wall.svg)\n\n";
    md += "| case | resolution | wall s | error | metric |\n|---|---|---|---|---|\n";
    for f in &suite.front {
        md += &format!(
            "| {} | {} | {:.1} | {} | {} |\n",
            f.0,
            f.1,
            f.2,
            fmt_value(f.3),
            f.4
        );
    }
    crate::durable::write_atomic(&dir.join("report.md"), md.as_bytes())
}

fn fmt_value(v: Real) -> String {
    if v == 0.0 || (v.abs() >= 1e-3 && v.abs() < 1e5) {
        format!("{v:.4}")
    } else {
        format!("{v:.3e}")
    }
}
