//! Progress where a user waits: a bar with ETA on a terminal; elsewhere (a batch job's log)
//! one `tracing` line every `--progress-every` seconds; nothing with `-q`.
use indicatif::{ProgressBar, ProgressStyle};
use std::time::{Duration, Instant};

/// How progress is shown, from the global flags.
#[derive(Clone, Copy, Debug)]
pub struct ProgressMode {
    /// `-q`: nothing.
    pub quiet: bool,
    /// Seconds between log lines off a terminal.
    pub every: f64,
}

/// One job's progress: call [`Ticker::update`] as often as convenient.
pub struct Ticker {
    bar: Option<ProgressBar>,
    every: Option<Duration>,
    what: &'static str,
    started: Instant,
    last: Instant,
    /// Fraction done at the first update (a resumed run starts part way).
    f0: Option<f64>,
}

impl Ticker {
    /// A ticker for `what` ("run", "analyze", "verify").
    pub fn new(mode: ProgressMode, what: &'static str) -> Self {
        let terminal = std::io::IsTerminal::is_terminal(&std::io::stderr());
        let bar = (!mode.quiet && terminal).then(|| {
            let b = ProgressBar::new(1000);
            b.set_style(
                ProgressStyle::with_template("{bar:40} {msg} [{elapsed_precise} < {eta_precise}]")
                    .expect("valid template"),
            );
            b
        });
        let every = (!mode.quiet && !terminal).then(|| Duration::from_secs_f64(mode.every));
        let now = Instant::now();
        Self {
            bar,
            every,
            what,
            started: now,
            last: now,
            f0: None,
        }
    }

    /// `done` in [0, 1]; `msg` describes the state (only built when it is shown).
    pub fn update(&mut self, done: f64, msg: impl FnOnce() -> String) {
        self.show(done, false, msg)
    }

    /// As [`Ticker::update`], and off a terminal a line now whatever the interval (a
    /// milestone: the start of a verification run).
    pub fn milestone(&mut self, done: f64, msg: impl FnOnce() -> String) {
        self.show(done, true, msg)
    }

    fn show(&mut self, done: f64, now: bool, msg: impl FnOnce() -> String) {
        let f0 = *self.f0.get_or_insert(done);
        if let Some(b) = &self.bar {
            b.set_position((1000.0 * done.clamp(0.0, 1.0)) as u64);
            b.set_message(msg());
            return;
        }
        let Some(every) = self.every else { return };
        if !now && self.last.elapsed() < every {
            return;
        }
        self.last = Instant::now();
        let el = self.started.elapsed().as_secs_f64();
        let eta = if done > f0 && done > 0.0 {
            hms(el * (1.0 - done) / (done - f0))
        } else {
            "unknown".into()
        };
        tracing::info!(
            "{} progress: {:.1} % done, {}, elapsed {}, ETA {eta}",
            self.what,
            100.0 * done,
            msg(),
            hms(el)
        );
    }

    /// Remove the bar.
    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}

/// Seconds as h:mm:ss.
fn hms(s: f64) -> String {
    let s = s.max(0.0).round() as u64;
    format!("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
}
