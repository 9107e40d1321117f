//! Styles `union` and `intersect`: a region made of other regions.
//!
//! The members are owned copies (`Box<dyn Region>`); each keeps its own
//! side and motion. Wrapped in a [`super::ShapeRegion`], the compound gets a
//! side and a motion of its own.

use super::{Bounds, Region, Shape, SurfaceHit};
use nalgebra::Vector3;

/// How the members are combined.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CompoundKind {
    /// A point is in the union if it is in any member.
    Union,
    /// A point is in the intersection if it is in every member.
    Intersect,
}

/// A union or intersection of two or more regions.
#[derive(Debug)]
pub struct Compound {
    kind: CompoundKind,
    members: Vec<Box<dyn Region>>,
}

impl Clone for Compound {
    fn clone(&self) -> Self {
        Compound {
            kind: self.kind,
            members: self.members.iter().map(|m| m.clone_box()).collect(),
        }
    }
}

impl Compound {
    /// Combines `members` (at least 2, as in LAMMPS).
    pub fn new(kind: CompoundKind, members: Vec<Box<dyn Region>>) -> Result<Self, String> {
        if members.len() < 2 {
            let name = match kind {
                CompoundKind::Union => "union",
                CompoundKind::Intersect => "intersect",
            };
            return Err(format!(
                "region {name} needs at least 2 regions, got {}",
                members.len()
            ));
        }
        Ok(Compound { kind, members })
    }

    /// The union of `members`.
    pub fn union(members: Vec<Box<dyn Region>>) -> Result<Self, String> {
        Self::new(CompoundKind::Union, members)
    }

    /// The intersection of `members`.
    pub fn intersect(members: Vec<Box<dyn Region>>) -> Result<Self, String> {
        Self::new(CompoundKind::Intersect, members)
    }

    /// Whether a surface point `y` of member `index`, with that member's
    /// outward normal `n`, is on the surface of the compound: for a union,
    /// just outside `y` must be outside every other member; for an
    /// intersection, just inside `y` must be inside every other member.
    fn on_surface(&self, index: usize, y: &Vector3<f64>, n: &Vector3<f64>) -> bool {
        // A step far below any geometric length yet above round-off of y.
        let step = 1e-9 * (1.0 + y.amax());
        let mut others = self
            .members
            .iter()
            .enumerate()
            .filter(|(j, _)| *j != index)
            .map(|(_, m)| m);
        match self.kind {
            CompoundKind::Union => {
                let probe = y + n * step;
                others.all(|m| !m.contains(&probe))
            }
            CompoundKind::Intersect => {
                let probe = y - n * step;
                others.all(|m| m.contains(&probe))
            }
        }
    }
}

impl Shape for Compound {
    fn inside(&self, x: &Vector3<f64>) -> bool {
        match self.kind {
            CompoundKind::Union => self.members.iter().any(|m| m.contains(x)),
            CompoundKind::Intersect => self.members.iter().all(|m| m.contains(x)),
        }
    }

    /// Union: the box around all members (unknown if any member's is).
    /// Intersection: the overlap of the known members' boxes.
    fn extent(&self) -> Option<Bounds> {
        let boxes = self.members.iter().map(|m| m.bounding_box());
        match self.kind {
            CompoundKind::Union => boxes
                .collect::<Option<Vec<_>>>()?
                .into_iter()
                .reduce(|a, b| merge(a, b, true)),
            CompoundKind::Intersect => boxes.flatten().reduce(|a, b| merge(a, b, false)),
        }
    }

    /// Distance to the compound's surface:
    /// - outside a union or inside an intersection it is exact: the nearest
    ///   member surface (every member's surface point that close is on the
    ///   compound's surface);
    /// - on the other side, the nearest member-surface point that is on the
    ///   compound's surface (LAMMPS's union/intersect contact selection),
    ///   exact whenever the nearest compound-surface point is also the
    ///   nearest point of some member's surface; if every member's nearest
    ///   point is buried, the largest member distance, a lower bound on the
    ///   true one.
    fn surface(&self, x: &Vector3<f64>) -> Option<SurfaceHit> {
        let hits: Vec<(usize, bool, SurfaceHit)> = self
            .members
            .iter()
            .enumerate()
            .filter_map(|(i, m)| Some((i, m.contains(x), m.surface_distance(x)?)))
            .collect();
        let nearest =
            |hits: &mut dyn Iterator<Item = SurfaceHit>| hits.min_by(|a, b| a.0.total_cmp(&b.0));
        let exact_side = match self.kind {
            CompoundKind::Union => !self.inside(x),
            CompoundKind::Intersect => self.inside(x),
        };
        if exact_side {
            return nearest(&mut hits.iter().map(|h| h.2));
        }
        let on_compound_surface = hits.iter().filter(|(i, contained, (distance, normal))| {
            // Inside the member the surface lies ahead along the outward
            // normal, outside it lies behind.
            let sign = if *contained { 1.0 } else { -1.0 };
            let foot = x + normal * (sign * distance);
            self.on_surface(*i, &foot, normal)
        });
        nearest(&mut on_compound_surface.map(|h| h.2)).or_else(|| {
            // Members whose own surface separates x from the compound's outside.
            let union = self.kind == CompoundKind::Union;
            hits.iter()
                .filter(|(_, contained, _)| *contained == union)
                .map(|h| h.2)
                .max_by(|a, b| a.0.total_cmp(&b.0))
        })
    }
}

/// Box around both (`outer`) or overlap of both boxes.
fn merge(a: Bounds, b: Bounds, outer: bool) -> Bounds {
    if outer {
        (a.0.inf(&b.0), a.1.sup(&b.1))
    } else {
        (a.0.sup(&b.0), a.1.inf(&b.1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::system::region::{Block, ShapeRegion, Side, Sphere};

    fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }

    fn block(lo: Vector3<f64>, hi: Vector3<f64>) -> Box<dyn Region> {
        Box::new(ShapeRegion::new(Block::new(lo, hi).unwrap(), Side::In))
    }

    /// Two unit-thick slabs in x: A = [0, 2], B = [1, 3] (y, z in [0, 1]).
    fn pair() -> Vec<Box<dyn Region>> {
        vec![
            block(v(0.0, 0.0, 0.0), v(2.0, 1.0, 1.0)),
            block(v(1.0, 0.0, 0.0), v(3.0, 1.0, 1.0)),
        ]
    }

    #[test]
    fn truth_tables() {
        let union = ShapeRegion::new(Compound::union(pair()).unwrap(), Side::In);
        let inter = ShapeRegion::new(Compound::intersect(pair()).unwrap(), Side::In);
        let union_out = ShapeRegion::new(Compound::union(pair()).unwrap(), Side::Out);
        // (point, in A, in B)
        let cases = [
            (v(0.5, 0.5, 0.5), true, false),
            (v(1.5, 0.5, 0.5), true, true),
            (v(2.5, 0.5, 0.5), false, true),
            (v(3.5, 0.5, 0.5), false, false),
        ];
        for (x, a, b) in cases {
            assert_eq!(union.contains(&x), a || b, "union {x:?}");
            assert_eq!(inter.contains(&x), a && b, "intersect {x:?}");
            assert_eq!(union_out.contains(&x), !(a || b), "union side out {x:?}");
        }
        assert!(Compound::union(pair().into_iter().take(1).collect()).is_err());
    }

    #[test]
    fn bounding_boxes() {
        let union = Compound::union(pair()).unwrap();
        assert_eq!(
            union.extent().unwrap(),
            (v(0.0, 0.0, 0.0), v(3.0, 1.0, 1.0))
        );
        let inter = Compound::intersect(pair()).unwrap();
        assert_eq!(
            inter.extent().unwrap(),
            (v(1.0, 0.0, 0.0), v(2.0, 1.0, 1.0))
        );
        // A side-out member has no box: the union's is unknown, the
        // intersection keeps the other member's.
        let hole: Box<dyn Region> = Box::new(ShapeRegion::new(
            Sphere::new(v(0.0, 0.0, 0.0), 0.5).unwrap(),
            Side::Out,
        ));
        let members = vec![block(v(-1.0, -1.0, -1.0), v(1.0, 1.0, 1.0)), hole];
        assert!(Compound::union(members.clone()).unwrap().extent().is_none());
        let shell = Compound::intersect(members).unwrap();
        assert_eq!(
            shell.extent().unwrap(),
            (v(-1.0, -1.0, -1.0), v(1.0, 1.0, 1.0))
        );
    }

    #[test]
    fn union_surface_skips_buried_faces() {
        let union = Compound::union(pair()).unwrap();
        // At (1.9, 0.5, 0.8), inside both: A's face x = 2 is nearest (0.1)
        // but buried in B, so the top face z = 1 (0.2) is the union's nearest.
        let (d, n) = union.surface(&v(1.9, 0.5, 0.8)).unwrap();
        // 1 - 0.8 in f64: 1 ulp.
        assert!((d - 0.2).abs() < 1e-15);
        assert_eq!(n, v(0.0, 0.0, 1.0));
        // From outside at x = 3.5: B's face x = 3 is the union's surface.
        let (d, n) = union.surface(&v(3.5, 0.5, 0.5)).unwrap();
        assert_eq!((d, n), (0.5, v(1.0, 0.0, 0.0)));
    }

    #[test]
    fn intersection_surface_uses_inner_faces() {
        let inter = Compound::intersect(pair()).unwrap();
        // Inside the overlap [1, 2] at x = 1.8: A's face x = 2 at 0.2 bounds it.
        let (d, n) = inter.surface(&v(1.8, 0.5, 0.5)).unwrap();
        // 2 - 1.8 in f64: 1 ulp.
        assert!((d - 0.2).abs() < 1e-15);
        assert_eq!(n, v(1.0, 0.0, 0.0));
        // Hollow shell (block minus ball): inside the shell near the ball.
        let hole: Box<dyn Region> = Box::new(ShapeRegion::new(
            Sphere::new(v(0.0, 0.0, 0.0), 0.5).unwrap(),
            Side::Out,
        ));
        let shell =
            Compound::intersect(vec![block(v(-1.0, -1.0, -1.0), v(1.0, 1.0, 1.0)), hole]).unwrap();
        let (d, n) = shell.surface(&v(0.0, 0.0, 0.6)).unwrap();
        // 0.6 - 0.5 in f64: 1 ulp. The shell's outward normal points into the hole.
        assert!((d - 0.1).abs() < 1e-15);
        assert_eq!(n, v(0.0, 0.0, -1.0));
    }

    #[test]
    fn buried_nearest_faces_fall_back_to_a_lower_bound() {
        // A = [0, 2] x [0, 1] x [0, 1], B = [1.2, 3] x [-0.2, 1.2] x [0, 1].
        let union = Compound::union(vec![
            block(v(0.0, 0.0, 0.0), v(2.0, 1.0, 1.0)),
            block(v(1.2, -0.2, 0.0), v(3.0, 1.2, 1.0)),
        ])
        .unwrap();
        // At (1.6, 0.5, 0.5) A's nearest face (x = 2) lies inside B and B's
        // (x = 1.2) inside A, both 0.4 away. The true distance is 0.5 (the
        // z faces); the fallback returns 0.4, a lower bound.
        let (d, _) = union.surface(&v(1.6, 0.5, 0.5)).unwrap();
        // 2 - 1.6 and 1.6 - 1.2 in f64: a few ulps.
        assert!((d - 0.4).abs() < 1e-15, "{d}");
    }
}
