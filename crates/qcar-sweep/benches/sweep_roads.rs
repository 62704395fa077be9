//! Building sweep cases on an ISO 8608 road: what a case costs when its road is shared
//! (the base road, or a cached profile at another speed) against synthesising the
//! profile for it.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use qcar::road::Iso8608Spec;
use qcar_sweep::SweepFile;

const BASE: &str = r#"
    metrics = ["aw"]
    [base.road]
    type = "iso8608"
"#;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("sweep_roads");
    g.throughput(Throughput::Elements(1));
    for (name, grid) in [
        (
            "case_base_road",
            "c1 = { from = 500.0, to = 3000.0, steps = 1000 }",
        ),
        (
            "case_cached_profile_new_speed",
            "\"road.speed\" = { from = 5.0, to = 30.0, steps = 1000 }",
        ),
    ] {
        let plan = SweepFile::from_toml(&format!("{BASE}[grid]\n{grid}\n"), "bench")
            .and_then(|f| f.to_plan())
            .expect("valid");
        let mut values = Vec::new();
        let mut i = 0;
        g.bench_function(name, |b| {
            b.iter(|| {
                i = (i + 1) % plan.design.len();
                plan.case(i, &mut values).expect("case")
            })
        });
    }
    let spec = Iso8608Spec::default();
    g.sample_size(20);
    g.bench_function("synthesise_default_profile", |b| {
        b.iter(|| spec.build("road").expect("valid"))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
