//! Helpers shared by the neighbour tests: a small PRNG, point sets, periodic
//! images and the O(N^2) reference search.

use nalgebra::Vector3;

use super::NeighborList;

/// SplitMix64: a tiny deterministic generator (no `rand` dependency).
pub struct Rng(pub u64);

impl Rng {
    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform integer in `0..n`.
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
}

/// `n` uniform points in `[0, lengths)` (a zero length gives a flat direction).
pub fn random_points(rng: &mut Rng, n: usize, lengths: Vector3<f64>) -> Vec<Vector3<f64>> {
    (0..n)
        .map(|_| Vector3::new(rng.uniform(), rng.uniform(), rng.uniform()).component_mul(&lengths))
        .collect()
}

/// Tags `1..=n` in a shuffled order, so that tag order differs from index order.
pub fn shuffled_tags(rng: &mut Rng, n: usize) -> Vec<i64> {
    let mut tags: Vec<i64> = (1..=n as i64).collect();
    for i in (1..n).rev() {
        tags.swap(i, rng.below(i + 1));
    }
    tags
}

/// Local points followed by all their periodic images in the 26 (or 8 when
/// `lengths.z == 0`) neighbouring boxes, images carrying the original's tag.
pub fn with_images(
    local: &[Vector3<f64>],
    tags: &[i64],
    lengths: Vector3<f64>,
) -> (Vec<Vector3<f64>>, Vec<i64>) {
    let mut x = local.to_vec();
    let mut t = tags.to_vec();
    let kz = if lengths.z == 0.0 { 0 } else { 1 };
    for sz in -kz..=kz {
        for sy in -1..=1 {
            for sx in -1..=1 {
                if (sx, sy, sz) == (0, 0, 0) {
                    continue;
                }
                let shift = Vector3::new(sx as f64, sy as f64, sz as f64).component_mul(&lengths);
                x.extend(local.iter().map(|p| p + shift));
                t.extend_from_slice(tags);
            }
        }
    }
    (x, t)
}

/// The O(N^2) reference: for each local atom, every other atom with
/// `(x_j - x_i).norm_squared() <= radius^2`, sorted by (tag, x, y, z, index).
pub fn brute_force(
    positions: &[Vector3<f64>],
    tags: &[i64],
    n_local: usize,
    radius: f64,
) -> Vec<Vec<u32>> {
    let r2 = radius * radius;
    (0..n_local)
        .map(|i| {
            let mut l: Vec<u32> = (0..positions.len())
                .filter(|&j| j != i && (positions[j] - positions[i]).norm_squared() <= r2)
                .map(|j| j as u32)
                .collect();
            l.sort_by(|&a, &b| {
                let (pa, pb) = (positions[a as usize], positions[b as usize]);
                (tags[a as usize], pa.x, pa.y, pa.z, a)
                    .partial_cmp(&(tags[b as usize], pb.x, pb.y, pb.z, b))
                    .expect("finite test positions")
            });
            l
        })
        .collect()
}

/// The lists of a built `NeighborList`, one `Vec` per local atom.
pub fn lists(list: &NeighborList) -> Vec<Vec<u32>> {
    (0..list.n_local()).map(|i| list.iter(i).to_vec()).collect()
}

/// A rayon pool with `threads` threads.
pub fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .expect("a local rayon pool")
}
