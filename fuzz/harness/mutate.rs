//! The stable property tests' input generator: the committed fuzz corpus of a target
//! (`fuzz/corpus/T`, minimised seeds and the inputs that once crashed) and, from a fixed
//! seed, random mutations of it of the kinds libFuzzer makes (bytes flipped, set to
//! delimiter/digit/sign characters, inserted, deleted, repeated, truncated, spliced), plus
//! plain random bytes. Deterministic, so a failure reproduces; no nightly toolchain.

#![allow(dead_code)]

use std::path::PathBuf;

/// The committed corpus of `target`; panics when it is missing or empty, so the test
/// cannot pass without its seeds.
pub fn corpus(target: &str) -> Vec<Vec<u8>> {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fuzz/corpus")
        .join(target);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("fuzz corpus {}: {e}", dir.display()))
        .map(|e| e.expect("corpus entry").path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    let seeds: Vec<Vec<u8>> = files
        .iter()
        .map(|p| std::fs::read(p).expect("corpus file"))
        .collect();
    assert!(!seeds.is_empty(), "empty fuzz corpus {}", dir.display());
    seeds
}

/// xorshift64* (Vigna 2016): enough for choosing mutations.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed | 1)
    }
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    pub fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next() % n as u64) as usize
        }
    }
}

const INTERESTING: &[u8] = b"\0\xff\x7f\x80,;\t \n\r#.-+eE0159naif\"'=[]{}";

fn mutate_once(rng: &mut Rng, v: &mut Vec<u8>, seeds: &[Vec<u8>]) {
    let len = v.len();
    match rng.below(8) {
        0 if len > 0 => {
            let i = rng.below(len);
            v[i] ^= 1 << rng.below(8);
        }
        1 if len > 0 => {
            let i = rng.below(len);
            v[i] = INTERESTING[rng.below(INTERESTING.len())];
        }
        2 => {
            let i = rng.below(len + 1);
            let n = 1 + rng.below(8);
            for _ in 0..n {
                let b = if rng.below(2) == 0 {
                    INTERESTING[rng.below(INTERESTING.len())]
                } else {
                    rng.next() as u8
                };
                v.insert(i, b);
            }
        }
        3 if len > 0 => {
            let i = rng.below(len);
            let n = 1 + rng.below((len - i).min(64));
            v.drain(i..i + n);
        }
        4 if len > 0 => {
            let i = rng.below(len);
            let n = 1 + rng.below((len - i).min(64));
            let piece: Vec<u8> = v[i..i + n].to_vec();
            let at = rng.below(len + 1);
            v.splice(at..at, piece);
        }
        5 => v.truncate(rng.below(len + 1)),
        6 if len >= 4 => {
            // A little-endian u32 length or count set to an extreme.
            let i = rng.below(len - 3);
            let x: u32 = [0, 1, 0x7fff_ffff, 0xffff_ffff, 0x8000_0000][rng.below(5)];
            v[i..i + 4].copy_from_slice(&x.to_le_bytes());
        }
        _ => {
            let other = &seeds[rng.below(seeds.len())];
            if !other.is_empty() {
                let i = rng.below(other.len());
                let at = rng.below(len + 1);
                v.splice(at..at, other[i..].iter().take(256).copied());
            }
        }
    }
}

/// The corpus itself, then `n` mutated or random inputs from `seed`.
pub fn cases(seeds: &[Vec<u8>], n: usize, seed: u64) -> Vec<Vec<u8>> {
    let mut rng = Rng::new(seed);
    let mut out: Vec<Vec<u8>> = seeds.to_vec();
    for k in 0..n {
        if k % 16 == 15 {
            let len = rng.below(200);
            out.push((0..len).map(|_| rng.next() as u8).collect());
            continue;
        }
        let mut v = seeds[rng.below(seeds.len())].clone();
        for _ in 0..1 + rng.below(4) {
            mutate_once(&mut rng, &mut v, seeds);
        }
        out.push(v);
    }
    out
}
