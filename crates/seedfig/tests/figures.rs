//! The seed figures drawn from a synthetic result (no DEM run): every
//! figure is written beside the HDF5 path, and fig. 4 has one marker per
//! condition of the grid in the shape of its angle, one line per speed and
//! a legend of the angles, with its captions and axis labels.

use std::path::Path;

use dem::experiments::mobility::Mobility;
use seedfig::{CellResult, Grid, PdfSet, Results, figures};
use splash::{CellStats, ImpactRecord};

/// Ejecta of the one impact of cell `(a, v, s)`: a known, distinct count.
fn n_ejecta(a: usize, v: usize, s: usize) -> usize {
    1 + a + 2 * v + 4 * s
}

fn results() -> Results<2> {
    let grid = Grid {
        angles: vec![5.0, 10.0],
        speeds: vec![5.0, 10.0],
        shields: vec![0.01, 0.03],
    };
    let mut cells = vec![];
    for c in 0..grid.len() {
        let (a, v, s) = grid.index(c);
        let rec = ImpactRecord {
            rebound: Some([1.0, 0.5]),
            ejecta: (0..n_ejecta(a, v, s))
                .map(|k| [0.1 * k as f64, 0.2 + 0.1 * k as f64])
                .collect(),
        };
        let speed_gd = 10.0 * grid.speeds[v];
        cells.push(CellResult {
            u_ratio: 2.0,
            speed_gd,
            stats: CellStats::from_records(std::slice::from_ref(&rec), speed_gd),
            records: vec![rec],
            wind_mobilized: 0,
            came_to_rest: 0,
        });
    }
    let mob = |shields: f64, p: f64| Mobility {
        shields,
        moved: 1,
        grains: 10,
        probability: p,
    };
    let speed: Vec<f64> = (0..20).map(|k| -1.0 + 0.2 * k as f64).collect();
    Results {
        grid,
        cells,
        mob_shields: vec![0.0, 0.03],
        mob_runs: vec![vec![mob(0.0, 0.0)], vec![mob(0.03, 2e-3)]],
        mob_mean: vec![0.0, 2e-3],
        critical: Some(0.03),
        traced: vec![],
        forces: None,
        pdfs: vec![PdfSet {
            shields: 0.03,
            angle: 10.0,
            angle_samples: speed.iter().map(|x| 0.5 * x).collect(),
            speed,
            ..PdfSet::default()
        }],
        grains: 10,
        width: 20.0,
        beds: vec![],
        particle_steps: 0,
    }
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// Filled `<circle>` elements of `svg`.
fn filled_circles(svg: &str) -> usize {
    svg.split("<circle ")
        .skip(1)
        .filter(|c| !c.split("/>").next().unwrap_or("").contains("fill=\"none\""))
        .count()
}

#[test]
fn figures_of_a_known_result() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("seed.h5");
    let r = results();
    let physics = aeolian_core::Physics::default();
    let files = figures::write_all::<2>(&out, &physics, &r).unwrap();
    assert_eq!(files.len(), 7);
    for (k, f) in files.iter().enumerate() {
        assert_eq!(f.parent(), Some(dir.path()));
        let name = f.file_name().unwrap().to_string_lossy().to_string();
        assert!(name.starts_with(&format!("seed_fig{}_", k + 1)), "{name}");
        assert!(read(f).starts_with("<svg"), "{name}");
    }

    let fig4 = read(&files[3]);
    for text in [
        "Fig. 4: ejecta per impact (10 grains; 1-1 impacts per condition)",
        "Shields number tau*",
        "N_ej (mean per impact)",
        "V = 5 u* (mean over alpha)",
        "V = 10 u* (mean over alpha)",
        "alpha = 5 deg",
        "alpha = 10 deg",
    ] {
        assert!(fig4.contains(text), "fig. 4 lacks `{text}`");
    }
    // angle 0: circles, angle 1: triangles; 4 conditions each, and one
    // black legend sample each
    assert_eq!(filled_circles(&fig4), 4 + 1);
    assert_eq!(fig4.matches("<polygon ").count(), 4 + 1);
    // the speeds' lines (2 points each) and their legend samples
    let lines: Vec<usize> = fig4
        .split("<polyline ")
        .skip(1)
        .filter(|p| p.contains("stroke-width=\"2\""))
        .map(|p| {
            let pts = p
                .split("points=\"")
                .nth(1)
                .unwrap()
                .split('"')
                .next()
                .unwrap();
            pts.split_whitespace().count()
        })
        .collect();
    assert_eq!(lines.iter().filter(|&&n| n == 2).count(), 4, "{lines:?}");

    // fig. 1: the critical Shields number and the paper's value in the legend
    let fig1 = read(&files[0]);
    assert!(fig1.contains("critical tau* = 0.03 (first P &gt; 0)"));
    assert!(fig1.contains("paper: ~0.03"));
    assert!(fig1.contains("P [1/(sqrt(D/g) D)]"));
}

#[test]
fn grid_means_are_over_the_named_axis() {
    let r = results();
    let f = |c: &CellResult| c.stats.ejecta_mean;
    for v in 0..2 {
        for s in 0..2 {
            let want = (n_ejecta(0, v, s) + n_ejecta(1, v, s)) as f64 / 2.0;
            assert_eq!(r.mean_over_angles(v, s, &f), want);
        }
    }
    for a in 0..2 {
        for v in 0..2 {
            let want = (n_ejecta(a, v, 0) + n_ejecta(a, v, 1)) as f64 / 2.0;
            assert_eq!(r.mean_over_shields(a, v, &f), want);
        }
    }
}
