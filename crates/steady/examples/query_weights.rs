//! Which cells of the splash table the steady state queries, and how much:
//! the multilinear weight every query gives each corner cell, summed over
//! the impact threshold's search and the steady points of the default sweep,
//! for the default config on the shipped table (docs/default-table.md, the
//! doubling study):
//! `cargo run --release -p steady --example query_weights -- [TOP] [u* ...]`
//! prints the `TOP` (default 15) cells with the largest share of the summed
//! weight and the share of all cells together above 1 %; `u*` values replace
//! the default sweep. `STEADY_SET=key=value,...` overrides `[steady]` keys as
//! in the example `point_history`.

use std::sync::Mutex;

use aeolian_core::Physics;
use rand::Rng;
use splash::{ClampCounts, Moments, SplashDraw, SplashFunction, SplashTable};
use steady::{Problem, SteadyConfig};
use trajectory::TrajectoryConfig;

/// The table, with the summed multilinear weight of every cell's queries.
struct Recording<'a> {
    table: &'a SplashTable,
    weights: Mutex<Vec<f64>>,
}

impl Recording<'_> {
    fn record(&self, speed: f64, angle_deg: f64, shields: f64) {
        // upwind landings arrive mirrored (`draw_either_way`)
        let c = self.table.axes().corners(speed, angle_deg, shields);
        let mut w = self.weights.lock().unwrap();
        for &(cell, weight) in &c.cells {
            w[cell] += weight;
        }
    }
}

impl SplashFunction for Recording<'_> {
    fn draw(&self, speed: f64, angle_deg: f64, shields: f64, rng: &mut dyn Rng) -> SplashDraw {
        self.record(speed, angle_deg, shields);
        self.table.draw(speed, angle_deg, shields, rng)
    }

    fn moments(&self, speed: f64, angle_deg: f64, shields: f64) -> Moments {
        self.record(speed, angle_deg, shields);
        self.table.moments(speed, angle_deg, shields)
    }

    fn clamp_counts(&self) -> ClampCounts {
        self.table.clamp_counts()
    }
}

fn main() {
    let mut args = std::env::args().skip(1);
    let top: usize = args
        .next()
        .map_or(15, |a| a.parse().expect("TOP: an integer"));
    let mut cfg = SteadyConfig::default();
    if let Ok(sets) = std::env::var("STEADY_SET") {
        cfg = toml::from_str(&sets.replace(',', "\n")).expect("STEADY_SET: [steady] keys");
        cfg.validate().expect("STEADY_SET");
    }
    let u_stars: Vec<f64> = args.map(|a| a.parse().expect("u*: a number")).collect();
    let u_stars = if u_stars.is_empty() {
        cfg.u_stars.clone()
    } else {
        u_stars
    };
    let (physics, tcfg) = (Physics::default(), TrajectoryConfig::default());
    let table = steady::read_table(&cfg).expect("the splash table");
    let rec = Recording {
        table: &table,
        weights: Mutex::new(vec![0.0; table.axes().len()]),
    };
    let p = Problem {
        physics: &physics,
        trajectory: &tcfg,
        steady: &cfg,
        splash: &rec,
        seed: 1,
    };
    if let Ok(t) = steady::impact_threshold(&p) {
        println!("impact threshold {:.4} m/s", t.u_star);
    }
    for &u in &u_stars {
        let s = p.steady_state(u).expect("steady state");
        println!(
            "u* = {u}: Q = {:.4e} kg/m/s ({:?})",
            s.transport_rate, s.outcome
        );
    }
    let w = rec.weights.into_inner().unwrap();
    let total: f64 = w.iter().sum();
    let mut order: Vec<usize> = (0..w.len()).collect();
    order.sort_by(|&a, &b| w[b].total_cmp(&w[a]));
    println!(
        "{:>8} {:>8} {:>8} {:>8} {:>8}",
        "V[sqrtgD]", "angle", "tau*", "share%", "cum%"
    );
    let mut cum = 0.0;
    for &c in order.iter().take(top) {
        let (v, a, s) = table.axes().node(c);
        cum += w[c] / total;
        println!(
            "{v:>8} {a:>8} {s:>8} {:>8.2} {:>8.2}",
            100.0 * w[c] / total,
            100.0 * cum
        );
    }
    let above: Vec<usize> = order
        .iter()
        .copied()
        .filter(|&c| w[c] / total > 0.01)
        .collect();
    let share: f64 = above.iter().map(|&c| w[c] / total).sum();
    println!(
        "{} cells above 1 % take {:.1} % of the weight ({} queries' weight in all)",
        above.len(),
        100.0 * share,
        total
    );
}
