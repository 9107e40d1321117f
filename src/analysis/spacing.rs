//! The particle spacing of a lattice-built configuration, estimated from
//! the positions: the median distance from a particle to its nearest
//! neighbour (docs/analysis.md, "Particle spacing"). `talus analyze` uses
//! it on the first frame of a dump as the default bin width dx.

use std::collections::HashMap;

use nalgebra::Vector3;

/// Median nearest-neighbour distance of `points`, or `None` when no
/// particle has a neighbour closer than twice the trial cell size (fewer
/// than two points, or all coincident).
///
/// The trial cell size is `(V / N)^(1/d)` over the `d` dimensions in which
/// the points spread (`V` their bounding box in those dimensions); each
/// point looks for its nearest neighbour among the points of its own and
/// the adjacent cells, and points with no neighbour there are left out.
pub fn median_nn_distance(points: &[Vector3<f64>]) -> Option<f64> {
    if points.len() < 2 || points.iter().any(|p| !p.iter().all(|c| c.is_finite())) {
        return None;
    }
    let lo = points.iter().fold(points[0], |a, p| a.inf(p));
    let hi = points.iter().fold(points[0], |a, p| a.sup(p));
    let extent = hi - lo;
    let dims: Vec<usize> = (0..3).filter(|&d| extent[d] > 0.0).collect();
    if dims.is_empty() {
        return None;
    }
    let volume: f64 = dims.iter().map(|&d| extent[d]).product();
    let cell = (volume / points.len() as f64).powf(1.0 / dims.len() as f64);
    let key = |p: &Vector3<f64>| -> [i64; 3] {
        let mut k = [0i64; 3];
        for &d in &dims {
            k[d] = ((p[d] - lo[d]) / cell).floor() as i64;
        }
        k
    };
    let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
    for (i, p) in points.iter().enumerate() {
        grid.entry(key(p)).or_default().push(i);
    }
    let reach = |d: usize| if dims.contains(&d) { -1..=1 } else { 0..=0 };
    let mut nearest: Vec<f64> = Vec::with_capacity(points.len());
    for (i, p) in points.iter().enumerate() {
        let k = key(p);
        let mut best = f64::INFINITY;
        for a in reach(0) {
            for b in reach(1) {
                for c in reach(2) {
                    let Some(members) = grid.get(&[k[0] + a, k[1] + b, k[2] + c]) else {
                        continue;
                    };
                    for &j in members.iter().filter(|&&j| j != i) {
                        best = best.min((points[j] - p).norm());
                    }
                }
            }
        }
        if best.is_finite() && best > 0.0 {
            nearest.push(best);
        }
    }
    if nearest.is_empty() {
        return None;
    }
    nearest.sort_by(f64::total_cmp);
    Some(nearest[nearest.len() / 2])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lattice_gives_its_spacing() {
        // 10 x 4 x 7 simple cubic lattice of spacing 0.005 plus two far
        // outliers: the median is the spacing, to the rounding of the
        // coordinates (a few ulps).
        let dx = 0.005;
        let mut p = Vec::new();
        for i in 0..10 {
            for j in 0..4 {
                for k in 0..7 {
                    p.push(Vector3::new(i as f64, j as f64, k as f64) * dx);
                }
            }
        }
        p.push(Vector3::new(3.0, 0.0, 0.0));
        p.push(Vector3::new(0.0, 0.0, 2.0));
        let s = median_nn_distance(&p).expect("spacing");
        assert!((s - dx).abs() < 1e-15, "{s}");
        // A 2-D sheet (z constant): the same spacing.
        let flat: Vec<_> = p.iter().filter(|q| q.z == 0.0).copied().collect();
        let s2 = median_nn_distance(&flat).expect("spacing");
        assert!((s2 - dx).abs() < 1e-15, "{s2}");
        assert_eq!(median_nn_distance(&p[..1]), None);
        assert_eq!(median_nn_distance(&[Vector3::zeros(); 3]), None);
    }
}
