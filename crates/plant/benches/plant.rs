//! One 8400-step demonstration, one 8400-step execution open loop and one closed loop
//! (goal: well under 5 ms each).
#![allow(missing_docs)] // criterion_group! generates an undocumented public function

use criterion::{Criterion, criterion_group, criterion_main};
use forcegen_plant::{
    ExecOptions, PdGains, Plant, PlantParams, demo_seed, standard_demonstrations,
};

fn bench(c: &mut Criterion) {
    let plant = Plant::new(PlantParams::default()).unwrap();
    let spec = standard_demonstrations()[2].clone();
    c.bench_function("demonstrate_8400", |b| {
        b.iter(|| plant.demonstrate(&spec, demo_seed(3, 0)).unwrap())
    });
    let demo = plant.demonstrate(&spec, demo_seed(3, 0)).unwrap();
    let desired = demo.to_demonstration().unwrap().trajectory().clone();
    let forces = plant.oracle_discrete(&desired).unwrap();
    c.bench_function("execute_8400", |b| {
        b.iter(|| plant.execute(&forces, &ExecOptions::default()).unwrap())
    });
    let ideal = ExecOptions { ideal_sensors: true, ..Default::default() };
    c.bench_function("execute_8400_ideal", |b| b.iter(|| plant.execute(&forces, &ideal).unwrap()));
    let reference = plant.feedback_reference(&desired).unwrap();
    let gains = PdGains::standard(&plant.params().device).unwrap();
    c.bench_function("execute_closed_loop_8400", |b| {
        b.iter(|| {
            plant.execute_closed_loop(&forces, &reference, &gains, &ExecOptions::default()).unwrap()
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
