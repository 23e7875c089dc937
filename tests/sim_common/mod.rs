//! What the dynamics tests share: uniform random numbers and vectors from a seeded stream.

#![allow(dead_code)] // Each test file uses its own part.

use nalgebra::Vector3;
use rand::Rng;
use rand_chacha::ChaCha8Rng;

pub fn uniform(rng: &mut ChaCha8Rng, scale: f64) -> f64 {
    rng.random_range(-scale..scale)
}

pub fn vec3(rng: &mut ChaCha8Rng, scale: f64) -> Vector3<f64> {
    Vector3::new(
        uniform(rng, scale),
        uniform(rng, scale),
        uniform(rng, scale),
    )
}
