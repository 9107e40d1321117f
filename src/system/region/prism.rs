//! Style `prism`: `xlo xhi ylo yhi zlo zhi xy xz yz`, the parallelepiped
//! with origin `(xlo, ylo, zlo)` and edge vectors `A = (xhi-xlo, 0, 0)`,
//! `B = (xy, yhi-ylo, 0)`, `C = (xz, yz, zhi-zlo)` (LAMMPS tilt factors).

use super::{require_finite, Bounds, Shape, SurfaceHit};
use nalgebra::{Matrix2, Vector2, Vector3};

/// A parallelepiped.
#[derive(Debug, Clone, PartialEq)]
pub struct Prism {
    origin: Vector3<f64>,
    /// Edge vectors A, B, C.
    edges: [Vector3<f64>; 3],
    /// The six faces: (corner, edge u, edge v, outward unit normal).
    faces: [Face; 6],
}

/// A parallelogram face `corner + s u + t v`, `s, t` in `[0, 1]`.
#[derive(Debug, Clone, PartialEq)]
struct Face {
    corner: Vector3<f64>,
    u: Vector3<f64>,
    v: Vector3<f64>,
    normal: Vector3<f64>,
}

impl Prism {
    /// The parallelepiped of the given bounds (finite, `lo < hi`: a prism
    /// cannot be flat) and tilt factors (finite). A caller resolving LAMMPS
    /// `INF` can pass a large finite bound, as LAMMPS does (1e20).
    pub fn new(
        lo: Vector3<f64>,
        hi: Vector3<f64>,
        xy: f64,
        xz: f64,
        yz: f64,
    ) -> Result<Self, String> {
        require_finite(
            "prism",
            &["xlo", "ylo", "zlo", "xhi", "yhi", "zhi", "xy", "xz", "yz"],
            &[lo.x, lo.y, lo.z, hi.x, hi.y, hi.z, xy, xz, yz],
        )?;
        for (d, axis) in ["x", "y", "z"].iter().enumerate() {
            if lo[d] >= hi[d] {
                return Err(format!(
                    "region prism: {axis}lo = {} must be less than {axis}hi = {} (a prism cannot be flat)",
                    lo[d], hi[d]
                ));
            }
        }
        let a = Vector3::new(hi.x - lo.x, 0.0, 0.0);
        let b = Vector3::new(xy, hi.y - lo.y, 0.0);
        let c = Vector3::new(xz, yz, hi.z - lo.z);
        let center = lo + (a + b + c) * 0.5;
        let face = |corner: Vector3<f64>, u: Vector3<f64>, v: Vector3<f64>| {
            let mut normal = u.cross(&v).normalize();
            let face_center = corner + (u + v) * 0.5;
            if normal.dot(&(face_center - center)) < 0.0 {
                normal = -normal;
            }
            Face {
                corner,
                u,
                v,
                normal,
            }
        };
        let faces = [
            face(lo, b, c),
            face(lo + a, b, c),
            face(lo, a, c),
            face(lo + b, a, c),
            face(lo, a, b),
            face(lo + c, a, b),
        ];
        Ok(Prism {
            origin: lo,
            edges: [a, b, c],
            faces,
        })
    }

    /// Fractional coordinates of `x` along A, B, C (the edge matrix is upper
    /// triangular, so this is a back substitution).
    fn fractions(&self, x: &Vector3<f64>) -> Vector3<f64> {
        let [a, b, c] = &self.edges;
        let r = x - self.origin;
        let fc = r.z / c.z;
        let fb = (r.y - fc * c.y) / b.y;
        let fa = (r.x - fb * b.x - fc * c.x) / a.x;
        Vector3::new(fa, fb, fc)
    }
}

impl Face {
    /// Nearest point of the face to `x`.
    fn nearest(&self, x: &Vector3<f64>) -> Vector3<f64> {
        let w = x - self.corner;
        let gram = Matrix2::new(
            self.u.dot(&self.u),
            self.u.dot(&self.v),
            self.u.dot(&self.v),
            self.v.dot(&self.v),
        );
        let rhs = Vector2::new(w.dot(&self.u), w.dot(&self.v));
        if let Some(st) = gram.lu().solve(&rhs) {
            if (0.0..=1.0).contains(&st.x) && (0.0..=1.0).contains(&st.y) {
                return self.corner + self.u * st.x + self.v * st.y;
            }
        }
        // The projection falls outside: the nearest point is on an edge.
        let c = self.corner;
        let (u, v) = (self.u, self.v);
        [(c, u), (c, v), (c + u, v), (c + v, u)]
            .iter()
            .map(|(start, dir)| {
                let t = ((x - start).dot(dir) / dir.norm_squared()).clamp(0.0, 1.0);
                start + dir * t
            })
            .min_by(|p, q| (x - p).norm_squared().total_cmp(&(x - q).norm_squared()))
            .unwrap_or(c)
    }
}

impl Shape for Prism {
    fn inside(&self, x: &Vector3<f64>) -> bool {
        self.fractions(x).iter().all(|f| (0.0..=1.0).contains(f))
    }

    fn extent(&self) -> Option<Bounds> {
        let [a, b, c] = &self.edges;
        let mut lo = self.origin;
        let mut hi = self.origin;
        for corner in 0..8 {
            let mut p = self.origin;
            for (bit, edge) in [a, b, c].iter().enumerate() {
                if corner & (1 << bit) != 0 {
                    p += *edge;
                }
            }
            lo = lo.inf(&p);
            hi = hi.sup(&p);
        }
        Some((lo, hi))
    }

    fn surface(&self, x: &Vector3<f64>) -> Option<SurfaceHit> {
        let inside = self.inside(x);
        self.faces
            .iter()
            .map(|face| {
                let offset = x - face.nearest(x);
                let distance = offset.norm();
                let normal = if inside || distance == 0.0 {
                    face.normal
                } else {
                    offset / distance
                };
                (distance, normal)
            })
            .min_by(|p, q| p.0.total_cmp(&q.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }

    /// LAMMPS doc example `prism 0 10 0 10 0 10 2 0 0`.
    fn prism() -> Prism {
        Prism::new(v(0.0, 0.0, 0.0), v(10.0, 10.0, 10.0), 2.0, 0.0, 0.0).unwrap()
    }

    #[test]
    fn validation() {
        assert!(Prism::new(v(0.0, 0.0, 0.0), v(1.0, 1.0, 0.0), 0.0, 0.0, 0.0).is_err());
        assert!(Prism::new(v(0.0, 0.0, 0.0), v(1.0, f64::INFINITY, 1.0), 0.0, 0.0, 0.0).is_err());
        assert!(Prism::new(v(0.0, 0.0, 0.0), v(1.0, 1.0, 1.0), f64::NAN, 0.0, 0.0).is_err());
    }

    #[test]
    fn contains_follows_the_tilt() {
        let p = prism();
        // At y = 10 the x range is [2, 12]; at y = 5 it is [1, 11].
        assert!(p.inside(&v(11.5, 10.0, 5.0)));
        assert!(!p.inside(&v(1.5, 10.0, 5.0)));
        assert!(p.inside(&v(1.0, 5.0, 5.0)));
        assert!(!p.inside(&v(0.9, 5.0, 5.0)));
        assert!(p.inside(&v(10.9, 5.0, 5.0)));
        assert!(!p.inside(&v(11.1, 5.0, 5.0)));
        assert!(!p.inside(&v(5.0, 5.0, 10.1)));
        assert_eq!(p.extent().unwrap(), (v(0.0, 0.0, 0.0), v(12.0, 10.0, 10.0)));
    }

    #[test]
    fn untilted_prism_surface_matches_a_block() {
        use crate::system::region::Block;
        let p = Prism::new(v(0.0, 0.0, 0.0), v(2.0, 1.0, 3.0), 0.0, 0.0, 0.0).unwrap();
        let b = Block::new(v(0.0, 0.0, 0.0), v(2.0, 1.0, 3.0)).unwrap();
        for x in [
            v(1.0, 0.8, 1.5),
            v(5.0, 0.5, 7.0),
            v(-1.0, -2.0, -2.0),
            v(1.0, 0.5, 4.0),
        ] {
            let (dp, np) = p.surface(&x).unwrap();
            let (db, nb) = b.surface(&x).unwrap();
            // Same geometry by two algorithms: agreement to round-off.
            assert!((dp - db).abs() < 1e-12, "{x:?}: {dp} vs {db}");
            assert!((np - nb).norm() < 1e-12, "{x:?}: {np:?} vs {nb:?}");
        }
    }

    #[test]
    fn tilted_face_distance() {
        let p = prism();
        // The x-hi face is the plane through (10,0,0) spanned by (2,10,0) and z:
        // outward normal (10, -2, 0)/sqrt(104). A point inside near it:
        let x = v(10.0, 5.0, 5.0);
        let (d, n) = p.surface(&x).unwrap();
        let expected_n = v(10.0, -2.0, 0.0) / 104f64.sqrt();
        // Distance from (10,5,5) to the plane: |(0,5,0).n| = 10/sqrt(104).
        assert!((d - 10.0 / 104f64.sqrt()).abs() < 1e-12);
        assert!((n - expected_n).norm() < 1e-12);
    }
}
