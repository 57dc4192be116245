//! Shared generators for the decode tests.
#![allow(dead_code)]

use mpao_robot::SerialChain;
use rand::Rng;

/// A uniformly random configuration within the joint limits.
pub fn random_config<R: Rng>(chain: &SerialChain, rng: &mut R) -> Vec<f64> {
    chain
        .joints()
        .iter()
        .map(|j| rng.random_range(j.lower..=j.upper))
        .collect()
}
