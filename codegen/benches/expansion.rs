//! What `dh_robot!` costs at compile time: reading, validating and generating (the macro's
//! whole work, without the file system) for every robot and the scaling chains.

use criterion::{criterion_group, criterion_main, Criterion};
use dh_codegen::{generate, parse_robot, Source};
use std::hint::black_box;

fn expansion(c: &mut Criterion) {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    let files = [
        "robots/kuka_kr1000.yaml",
        "robots/franka_panda.yaml",
        "robots/stanford_arm.yaml",
        "benches/robots/chain_2.yaml",
        "benches/robots/chain_6.yaml",
        "benches/robots/chain_12.yaml",
        "benches/robots/chain_24.yaml",
        "benches/robots/chain_48.yaml",
    ];
    let mut group = c.benchmark_group("expansion");
    group.sample_size(10);
    for file in files {
        let text = std::fs::read_to_string(format!("{root}/{file}")).unwrap();
        let stem = file.rsplit('/').next().unwrap().trim_end_matches(".yaml");
        group.bench_function(stem, |b| {
            b.iter(|| {
                let robot = parse_robot(file, black_box(&text)).unwrap();
                generate(
                    &robot,
                    &Source {
                        display_path: file,
                        origin: file,
                        track: &[],
                    },
                    dh_codegen::variants::Variants::default(),
                    &quote::quote!(::dh_dynamics),
                )
            })
        });
    }
    group.finish();
}

criterion_group!(benches, expansion);
criterion_main!(benches);
