//! The whole reference study: 8 cases, each with RK4 at 0.005 s and the DOPRI5 reference,
//! run in parallel and tabulated (what `qcar study` computes before it draws).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use qcar_study::{ReportedValues, StudySpec};

fn bench(c: &mut Criterion) {
    let study = StudySpec::builtin()
        .and_then(|s| s.to_study())
        .expect("the shipped study is valid");
    let reported = ReportedValues::embedded().expect("the shipped values parse");
    let mut g = c.benchmark_group("study");
    g.sample_size(10);
    g.bench_function("8 cases, fixed step and reference", |b| {
        b.iter(|| black_box(study.run(&reported).expect("the study runs")))
    });
    g.bench_function("parse and validate scenarios/study.toml", |b| {
        b.iter(|| black_box(StudySpec::builtin().and_then(|s| s.to_study())))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
