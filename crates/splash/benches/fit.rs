//! The fitted splash law (`splash::fit`): the cost of fitting the shipped
//! table (`aeolian table fit`) and of one draw from the fitted law (the
//! per-impact cost of `steady.splash = "fit"`, beside one draw from the
//! table). Run with `cargo bench -p splash --bench fit`.

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use splash::{SplashFunction, SplashTable, fit_table};

fn bench(c: &mut Criterion) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/splash_table.h5");
    let table = SplashTable::read_hdf5(&path).unwrap();
    let fit = fit_table(&table).unwrap();
    let mut g = c.benchmark_group("fit");
    g.sample_size(10);
    g.bench_function("fit_table, shipped table (56 cells, 448 impacts)", |b| {
        b.iter(|| fit_table(black_box(&table)).unwrap())
    });
    let mut rng = aeolian_core::rng::stream(1, &[]);
    g.bench_function("one draw of the fitted law at V = 30, 12 deg", |b| {
        b.iter(|| fit.draw(black_box(30.0), 12.0, 0.0, &mut rng))
    });
    g.bench_function("one draw of the table at V = 30, 12 deg", |b| {
        b.iter(|| table.draw(black_box(30.0), 12.0, 0.0, &mut rng))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
