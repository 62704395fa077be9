//! What a sweep spends on a case outside the batch engine: building the case from the
//! design (a Latin hypercube over two parameters of the linear car) and writing its CSV
//! row (two parameters, six metrics), per case.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use qcar_sweep::output::format_rows;
use qcar_sweep::{run_rows, Rows, RunOptions, SweepFile};

const PLAN: &str = r#"
    metrics = ["peak_x1", "peak_v1", "peak_a1", "peak_x2", "peak_travel", "peak_tyre_load"]
    [base.vehicle]
    preset = "car"
    [base.road]
    type = "sine"
    [sample]
    method = "lhs"
    n = 4096
    seed = 1
    ranges = { c1 = [500.0, 3000.0], k1 = [1.0e4, 4.0e4] }
"#;

fn bench(c: &mut Criterion) {
    let plan = SweepFile::from_toml(PLAN, "bench")
        .and_then(|f| f.to_plan())
        .expect("valid plan");
    let mut rows: Option<Rows> = None;
    run_rows(&plan, 0, &RunOptions::default(), |r, _| {
        rows.get_or_insert_with(|| r.clone());
        Ok(())
    })
    .expect("sweep runs");
    let rows = rows.expect("one chunk");

    let mut g = c.benchmark_group("sweep_rows");
    g.throughput(Throughput::Elements(rows.len() as u64));
    let mut text = String::new();
    g.bench_function("format_csv", |b| {
        b.iter(|| {
            text.clear();
            format_rows(&rows, &plan.metrics, &mut text);
            text.len()
        })
    });
    g.throughput(Throughput::Elements(1));
    let mut values = Vec::new();
    let mut i = 0;
    g.bench_function("case_lhs", |b| {
        b.iter(|| {
            i = (i + 1) % plan.design.len();
            plan.case(i, &mut values).expect("case")
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
