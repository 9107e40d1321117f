//! `compute ID GROUP chunk/atom STYLE ARGS [KEYWORDS]`: assigns each atom
//! of the group to a chunk (an integer from 1; 0 for atoms in no chunk),
//! LAMMPS `compute chunk/atom`. The per-atom vector is the chunk ID; `fix
//! ave/chunk` averages per chunk.
//!
//! Styles:
//! - `bin/1d DIM ORIGIN DELTA`, `bin/2d DIM ORIGIN DELTA DIM ORIGIN DELTA`,
//!   `bin/3d ...`: layers of thickness DELTA along DIM (`x y z`), one of
//!   whose faces is at ORIGIN (`lower`, `center`, `upper` or a coordinate);
//!   the bins cover the box, and chunk IDs run over the first dimension
//!   slowest. Coordinates of a chunk are its bin centres.
//! - `type`: the chunk is the atom type (1 .. number of types).
//!
//! Keywords: `units box|lattice|reduced` (default lattice, as LAMMPS:
//! ORIGIN values and DELTA are multiplied by the lattice spacing; reduced:
//! fractions of the box, and the chunk coordinates are reduced too);
//! `discard yes|no|mixed` (default mixed for bins, which, without `bound`,
//! puts atoms outside the bins into the first or last bin; yes drops them);
//! `nchunk once|every` is accepted (talus sets up the bins on every use,
//! which follows a box that changes).
//!
//! The box of each use gives the bins: as in LAMMPS, an atom of a periodic
//! dimension is wrapped into the box first.

use super::registry::{ComputeArgs, ComputeStyleEntry, FIRST};
use crate::input::diagnostics::Result;
use crate::run::{Chunks, Compute, ComputeInfo, Evaluator};
use crate::system::System;

/// The registry entry.
pub const ENTRY: ComputeStyleEntry = ComputeStyleEntry {
    name: "chunk/atom",
    usage: "compute ID GROUP chunk/atom bin/1d DIM lower|center|upper|COORD DELTA [bin/2d, bin/3d: more DIM ORIGIN DELTA] | type  [units box|lattice|reduced] [discard yes|no|mixed] [nchunk once|every]",
    summary: "assign atoms to chunks: spatial bins or atom types",
    create,
};

/// Where the bins start in one dimension.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Origin {
    /// The lower face of the box.
    Lower,
    /// The centre of the box.
    Center,
    /// The upper face of the box.
    Upper,
    /// A coordinate (box units, or reduced).
    At(f64),
}

/// One binned dimension.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BinDim {
    /// 0, 1, 2 for x, y, z.
    pub dim: usize,
    /// Origin.
    pub origin: Origin,
    /// Bin width (box units, or reduced).
    pub delta: f64,
}

/// `discard`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Discard {
    /// Atoms outside every bin are in no chunk.
    Yes,
    /// Atoms outside go to the nearest bin.
    No,
    /// LAMMPS mixed: as no without `bound` (the only case talus has).
    Mixed,
}

/// How atoms are assigned.
#[derive(Clone, Debug, PartialEq)]
pub enum ChunkStyle {
    /// Spatial bins.
    Bins(Vec<BinDim>),
    /// Atom types.
    Type,
}

fn create(ca: &ComputeArgs) -> Result<Box<dyn Compute>> {
    let a = ca.args;
    a.count(FIRST + 1, usize::MAX)?;
    let style = a.choice(
        FIRST,
        "chunk/atom style",
        &["bin/1d", "bin/2d", "bin/3d", "type"],
    )?;
    let mut i = FIRST + 1;
    let mut bins = Vec::new();
    if style < 3 {
        for _ in 0..=style {
            let dim = a.choice(i, "bin dimension", &["x", "y", "z"])?;
            if dim == 2 && ca.system.dimension == 2 {
                return Err(a.error_at(i, "cannot bin along z in a 2d simulation"));
            }
            if bins.iter().any(|b: &BinDim| b.dim == dim) {
                return Err(a.error_at(i, "the same dimension is binned twice"));
            }
            let origin = match a.str(i + 1, "the origin: lower, center, upper or a coordinate")? {
                "lower" => Origin::Lower,
                "center" => Origin::Center,
                "upper" => Origin::Upper,
                _ => Origin::At(a.f64(i + 1, "the origin: lower, center, upper or a coordinate")?),
            };
            let delta = a.f64(i + 2, "the bin width")?;
            if delta <= 0.0 {
                return Err(a
                    .error_at(i + 2, format!("the bin width must be > 0, got {delta}"))
                    .expected("a positive bin width"));
            }
            bins.push(BinDim { dim, origin, delta });
            i += 3;
        }
    }
    let mut units = 1; // lattice
    let mut discard = if style < 3 {
        Discard::Mixed
    } else {
        Discard::Yes
    };
    while i < a.len() {
        match a.choice(i, "chunk/atom keyword", &["units", "discard", "nchunk"])? {
            0 => units = a.choice(i + 1, "units", &["box", "lattice", "reduced"])?,
            1 => {
                discard = match a.choice(i + 1, "discard setting", &["yes", "no", "mixed"])? {
                    0 => Discard::Yes,
                    1 => Discard::No,
                    _ => Discard::Mixed,
                }
            }
            _ => {
                a.choice(i + 1, "nchunk setting", &["once", "every"])?;
            }
        }
        i += 2;
    }
    if units == 1 {
        let s = ca.system.lattice.spacings();
        for b in &mut bins {
            b.delta *= s[b.dim];
            if let Origin::At(x) = &mut b.origin {
                *x *= s[b.dim];
            }
        }
    }
    Ok(Box::new(ChunkAtom {
        id: ca.id.clone(),
        group: ca.group.clone(),
        groupbit: ca.groupbit,
        style: if style < 3 {
            ChunkStyle::Bins(bins)
        } else {
            ChunkStyle::Type
        },
        reduced: units == 2,
        discard,
    }))
}

/// The compute.
#[derive(Clone, Debug)]
pub struct ChunkAtom {
    id: String,
    group: String,
    groupbit: u32,
    style: ChunkStyle,
    reduced: bool,
    discard: Discard,
}

/// The layers of one dimension: first face, width, count (LAMMPS
/// `ComputeChunkAtom::setup_bins`).
fn layers(
    lo_box: f64,
    hi_box: f64,
    origin: f64,
    delta: f64,
) -> std::result::Result<(f64, f64, usize), String> {
    let inv = 1.0 / delta;
    let lo = if origin < lo_box {
        let n = ((lo_box - origin) * inv) as i64;
        origin + n as f64 * delta
    } else {
        let n = ((origin - lo_box) * inv) as i64;
        let lo = origin - n as f64 * delta;
        if lo > lo_box {
            lo - delta
        } else {
            lo
        }
    };
    let hi = if origin < hi_box {
        let n = ((hi_box - origin) * inv) as i64;
        let hi = origin + n as f64 * delta;
        if hi < hi_box {
            hi + delta
        } else {
            hi
        }
    } else {
        let n = ((origin - hi_box) * inv) as i64;
        origin - n as f64 * delta
    };
    if lo > hi {
        return Err("invalid bin bounds in compute chunk/atom".into());
    }
    Ok((lo, delta, ((hi - lo) * inv + 0.5) as usize))
}

impl ChunkAtom {
    fn assign(&self, sys: &System) -> std::result::Result<Chunks, String> {
        let a = &sys.atoms;
        let n = a.nlocal;
        match &self.style {
            ChunkStyle::Type => {
                let ids = (0..n)
                    .map(|i| {
                        if a.mask[i] & self.groupbit != 0 {
                            a.kind[i] as usize
                        } else {
                            0
                        }
                    })
                    .collect();
                Ok(Chunks {
                    ids,
                    count: sys.ntypes,
                    coords: vec![Vec::new(); sys.ntypes],
                    ncoord: 0,
                    volume: None,
                })
            }
            ChunkStyle::Bins(bins) => {
                let dom = sys
                    .domain
                    .as_ref()
                    .ok_or("compute chunk/atom needs the simulation box")?;
                let (blo, bhi, len) = (dom.lo(), dom.hi(), dom.lengths());
                // Per binned dimension: (dim, first face, width, count) in box units.
                let mut setup = Vec::new();
                for b in bins {
                    let d = b.dim;
                    let (delta, origin) = if self.reduced {
                        let at = |f: f64| blo[d] + f * len[d];
                        (
                            b.delta * len[d],
                            match b.origin {
                                Origin::At(x) => at(x),
                                Origin::Lower => blo[d],
                                Origin::Center => 0.5 * (blo[d] + bhi[d]),
                                Origin::Upper => bhi[d],
                            },
                        )
                    } else {
                        (
                            b.delta,
                            match b.origin {
                                Origin::At(x) => x,
                                Origin::Lower => blo[d],
                                Origin::Center => 0.5 * (blo[d] + bhi[d]),
                                Origin::Upper => bhi[d],
                            },
                        )
                    };
                    let (lo, delta, count) = layers(blo[d], bhi[d], origin, delta)?;
                    if count == 0 {
                        return Err("compute chunk/atom: no bins fit the box".into());
                    }
                    setup.push((d, lo, delta, count));
                }
                let periodic = dom.periodicity();
                let total: usize = setup.iter().map(|s| s.3).product();
                let ids = (0..n)
                    .map(|i| {
                        if a.mask[i] & self.groupbit == 0 {
                            return 0;
                        }
                        let mut id = 0usize;
                        for &(d, lo, delta, count) in &setup {
                            let mut x = a.x[i][d];
                            if periodic[d] {
                                if x < blo[d] {
                                    x += len[d];
                                }
                                if x >= bhi[d] {
                                    x -= len[d];
                                }
                            }
                            // LAMMPS multiplies by the inverse width.
                            let mut k = ((x - lo) * (1.0 / delta)) as i64;
                            if x < lo {
                                k -= 1;
                            }
                            let last = count as i64 - 1;
                            if k < 0 || k > last {
                                if self.discard == Discard::Yes {
                                    return 0;
                                }
                                k = k.clamp(0, last);
                            }
                            id = id * count + k as usize;
                        }
                        id + 1
                    })
                    .collect();
                let mut coords = Vec::with_capacity(total);
                for c in 0..total {
                    let mut rest = c;
                    let mut xyz = vec![0.0; setup.len()];
                    for (m, &(d, lo, delta, count)) in setup.iter().enumerate().rev() {
                        let k = rest % count;
                        rest /= count;
                        let x = lo + (k as f64 + 0.5) * delta;
                        xyz[m] = if self.reduced {
                            (x - blo[d]) / len[d]
                        } else {
                            x
                        };
                    }
                    coords.push(xyz);
                }
                let mut volume = dom.volume();
                for &(d, _, delta, _) in &setup {
                    volume *= delta / len[d];
                }
                Ok(Chunks {
                    ids,
                    count: total,
                    ncoord: setup.len(),
                    coords,
                    volume: Some(volume),
                })
            }
        }
    }
}

impl Compute for ChunkAtom {
    fn id(&self) -> &str {
        &self.id
    }

    fn style(&self) -> &'static str {
        "chunk/atom"
    }

    fn group(&self) -> &str {
        &self.group
    }

    fn info(&self) -> ComputeInfo {
        ComputeInfo {
            per_atom: Some(0),
            chunks: true,
            ..ComputeInfo::default()
        }
    }

    fn reads_forces(&self) -> bool {
        false
    }

    fn per_atom(
        &self,
        ev: &mut dyn Evaluator,
        column: Option<usize>,
    ) -> std::result::Result<Vec<f64>, String> {
        if column.is_some() {
            return Err(format!(
                "c_{}[i]: compute chunk/atom has one value per atom (the chunk ID)",
                self.id
            ));
        }
        Ok(self
            .assign(ev.system())?
            .ids
            .into_iter()
            .map(|c| c as f64)
            .collect())
    }

    fn chunks(&self, ev: &mut dyn Evaluator) -> std::result::Result<Chunks, String> {
        self.assign(ev.system())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layers_cover_the_box_from_the_origin() {
        // lower origin: exact multiple.
        assert_eq!(layers(0.0, 1.0, 0.0, 0.25).unwrap(), (0.0, 0.25, 4));
        // a bin partly outside the box is kept.
        assert_eq!(layers(0.0, 1.0, 0.0, 0.3).unwrap().2, 4);
        // centre origin: a face at the centre.
        let (lo, _, n) = layers(-1.0, 1.0, 0.0, 0.3).unwrap();
        assert!((lo + 1.2).abs() < 1e-12 && n == 8, "{lo} {n}");
        // upper origin.
        let (lo, _, n) = layers(0.0, 1.0, 1.0, 0.4).unwrap();
        assert!((lo + 0.2).abs() < 1e-12 && n == 3, "{lo} {n}");
    }
}
