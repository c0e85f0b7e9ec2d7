//! Reading a fixture-sized demonstration (8400 rows, two axes): CSV parsing alone, and
//! the whole `read_demonstration` with Savitzky–Golay derivatives recomputed. The rows
//! are generated in memory, so the bench needs no file.
#![allow(missing_docs)]

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use forcegen_motion::{ReadOptions, Table, demonstration_from_table};

fn demonstration_csv(rows: usize) -> String {
    let mut s = String::from("t,x_n,x_p,v_n,v_p,f_n,f_p\n");
    for i in 0..rows {
        let t = i as f64 * 1e-3;
        let (xn, xp) = (0.01 * (1.0 - (-t).exp()), 0.05 * t / 8.4);
        s.push_str(&format!(
            "{t},{xn},{xp},{},{},{},{}\n",
            0.01 * (-t).exp(),
            0.05 / 8.4,
            10.0 * xn.sin(),
            -5.0 * xp.cos()
        ));
    }
    s
}

fn benches(c: &mut Criterion) {
    let text = demonstration_csv(8400);
    let mut g = c.benchmark_group("read_8400_rows");
    g.throughput(Throughput::Bytes(text.len() as u64));
    g.bench_function("table", |b| {
        b.iter(|| Table::from_reader(black_box(text.as_bytes()), Path::new("bench.csv"), true))
    });
    g.bench_function("demonstration_recompute", |b| {
        b.iter(|| {
            let t = Table::from_reader(black_box(text.as_bytes()), Path::new("bench.csv"), true)
                .unwrap();
            demonstration_from_table(&t, &ReadOptions::default()).unwrap()
        })
    });
    g.finish();
}

criterion_group!(csv_benches, benches);
criterion_main!(csv_benches);
