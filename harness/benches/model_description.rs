//! Parsing a large model description: 100 000 variables, as a big Modelica export has, each
//! with a start value (the duplicate-name and alias-start checks see every one). The checks
//! are hashed; scanned per variable, as they were until 2026-12-25, this took 25 s.

use criterion::{criterion_group, criterion_main, Criterion};
use ghv_harness::model_description::ModelDescription;

const VARIABLES: usize = 100_000;

fn xml() -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<fmiModelDescription fmiVersion=\"2.0\" modelName=\"Big\" \
         guid=\"{big}\">\n  <CoSimulation modelIdentifier=\"Big\"/>\n  <ModelVariables>\n",
    );
    for vr in 0..VARIABLES {
        s += &format!(
            "    <ScalarVariable name=\"body.x{vr}\" valueReference=\"{vr}\" \
             causality=\"local\" variability=\"continuous\"><Real start=\"{vr}\"/>\
             </ScalarVariable>\n"
        );
    }
    s + "  </ModelVariables>\n  <ModelStructure/>\n</fmiModelDescription>\n"
}

fn parse(c: &mut Criterion) {
    let xml = xml();
    let mut g = c.benchmark_group("model_description");
    g.sample_size(10);
    g.bench_function("parse_100k_variables", |b| {
        b.iter(|| {
            let md = ModelDescription::parse(&xml).expect("parses");
            assert_eq!(md.variables.len(), VARIABLES);
        })
    });
    g.finish();
}

criterion_group!(benches, parse);
criterion_main!(benches);
