//! Seeds and random streams: every random draw of the plant comes from a ChaCha8 stream
//! named here, so a recording depends only on its seed (docs/plant.md, "The model",
//! Demonstrator: the seeds and streams).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

/// Base of the execution seeds: run r of a bench uses `EXECUTION_SEED_BASE + r`.
pub const EXECUTION_SEED_BASE: u64 = 30000;

/// Random stream of the demonstrator's internal-model errors (ε_M, γ_n, γ_p).
pub const STREAM_INTERNAL_MODEL: u64 = 0;
/// Random streams of the motor noise, axis n then p.
pub const STREAM_MOTOR_NOISE: [u64; 2] = [1, 2];
/// Random streams of the JR3 white noise, axis n then p (each step: JR3_net, then JR3_a).
pub const STREAM_SENSOR_NOISE: [u64; 2] = [3, 4];
/// Random stream of the JR3 biases (net_n, net_p, a_n, a_p).
pub const STREAM_SENSOR_BIAS: u64 = 5;

/// Stream `s` of the generator seeded with `seed`.
pub(crate) fn stream(seed: u64, s: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(s);
    rng
}

/// One standard normal draw.
pub(crate) fn normal(rng: &mut ChaCha8Rng) -> f64 {
    rng.sample(StandardNormal)
}
