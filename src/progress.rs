//! Progress bars for long runs (indicatif); hidden with `--json` and when
//! standard error is not a terminal.

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

/// A bar of `len` steps named `unit`, with elapsed time and ETA.
pub fn bar(len: u64, unit: &str, quiet: bool) -> ProgressBar {
    let pb = ProgressBar::new(len);
    if quiet {
        pb.set_draw_target(ProgressDrawTarget::hidden());
    }
    let template =
        format!("{{msg}} [{{elapsed_precise}}] {{wide_bar}} {{pos}}/{{len}} {unit} (ETA {{eta}})");
    if let Ok(style) = ProgressStyle::with_template(&template) {
        pb.set_style(style);
    }
    pb
}

/// A bar that follows a library's progress callbacks
/// ([`splash::build::Progress`]: `start` sets the length, `stage` the
/// message, each finished item advances it).
pub struct Bar(pub ProgressBar);

impl splash::build::Progress for Bar {
    fn start(&self, items: usize, done: usize) {
        self.0.set_length(items as u64);
        self.0.set_position(done as u64);
    }
    fn stage(&self, what: &str) {
        self.0.set_message(what.to_string());
    }
    fn cell_done(&self, _item: usize) {
        self.0.inc(1);
    }
}
