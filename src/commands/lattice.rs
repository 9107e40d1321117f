//! The `lattice` command.

use super::args::Args;
use super::atom_util::{fmt_vec, unknown_keyword};
use super::CommandEntry;
use crate::input::diagnostics::Result;
use crate::simulation::Simulation;
use crate::system::lattice::{CustomCell, Lattice, LatticeParams, LatticeStyle};
use nalgebra::Vector3;

/// `lattice STYLE SCALE [keywords]`.
pub const LATTICE: CommandEntry = CommandEntry {
    name: "lattice",
    usage: "lattice none|sc|bcc|fcc|hcp|diamond|sq|sq2|hex|custom SCALE [origin X Y Z] [orient x|y|z I J K] [spacing X Y Z] [a1|a2|a3 X Y Z] [basis X Y Z]",
    summary: "define the lattice that create_atoms fills and that lattice units refer to",
    run: lattice,
};

const STYLES: &[&str] = &[
    "none", "sc", "bcc", "fcc", "hcp", "diamond", "sq", "sq2", "hex", "custom",
];

const KEYWORDS: &[&str] = &["origin", "orient", "spacing", "a1", "a2", "a3", "basis"];

fn style_of(k: usize) -> LatticeStyle {
    match STYLES[k] {
        "sc" => LatticeStyle::Sc,
        "bcc" => LatticeStyle::Bcc,
        "fcc" => LatticeStyle::Fcc,
        "hcp" => LatticeStyle::Hcp,
        "diamond" => LatticeStyle::Diamond,
        "sq" => LatticeStyle::Sq,
        "sq2" => LatticeStyle::Sq2,
        "hex" => LatticeStyle::Hex,
        "custom" => LatticeStyle::Custom(CustomCell {
            a: [Vector3::x(), Vector3::y(), Vector3::z()],
            basis: Vec::new(),
        }),
        _ => LatticeStyle::None,
    }
}

fn vec3(args: &Args, i: usize, what: &str) -> Result<Vector3<f64>> {
    Ok(Vector3::new(
        args.f64(i, what)?,
        args.f64(i + 1, what)?,
        args.f64(i + 2, what)?,
    ))
}

fn int3(args: &Args, i: usize, what: &str) -> Result<[i32; 3]> {
    let mut out = [0; 3];
    for (k, o) in out.iter_mut().enumerate() {
        let v = args.int(i + k, what)?;
        *o = i32::try_from(v).map_err(|_| {
            args.error_at(i + k, format!("orient component {v} is too large"))
                .expected("a small integer such as 1, -1, 2")
        })?;
    }
    Ok(out)
}

fn lattice(sim: &mut Simulation, args: &Args) -> Result<()> {
    args.count(2, usize::MAX)?;
    let k = args.choice(0, "lattice style", STYLES)?;
    let scale = args.f64(1, "the lattice scale")?;
    if scale <= 0.0 {
        return Err(args
            .error_at(1, format!("lattice scale must be positive, got {scale}"))
            .expected("a lattice constant (distance units), or a reduced density in lj units")
            .hint("e.g. lattice sc 0.01"));
    }
    if STYLES[k] == "none" {
        args.count(2, 2)?;
        sim.system.lattice = Lattice::none(scale).map_err(|m| args.error_at(1, m))?;
        return Ok(());
    }
    let mut params = LatticeParams::new(style_of(k), scale, sim.system.units, sim.system.dimension);
    let custom = STYLES[k] == "custom";
    let (mut a, mut basis) = ([Vector3::x(), Vector3::y(), Vector3::z()], Vec::new());
    // Where each kind of keyword was first given, to place later errors.
    let mut seen: [Option<usize>; 7] = [None; 7];
    let mut i = 2;
    while i < args.len() {
        let key = args
            .choice(i, "lattice keyword", KEYWORDS)
            .map_err(|_| unknown_keyword(args, i, KEYWORDS))?;
        seen[key].get_or_insert(i);
        if (3..=6).contains(&key) && !custom {
            return Err(args
                .error_at(
                    i,
                    format!("lattice keyword {} is only for style custom", KEYWORDS[key]),
                )
                .hint("use lattice custom SCALE a1 ... a2 ... a3 ... basis ..."));
        }
        match KEYWORDS[key] {
            "origin" => {
                let o = vec3(args, i + 1, "an origin fraction")?;
                for d in 0..3 {
                    if !(o[d] >= 0.0 && o[d] < 1.0) {
                        return Err(args
                            .error_at(
                                i + 1 + d,
                                format!("lattice origin {} is not in [0, 1)", o[d]),
                            )
                            .expected("fractions of the lattice spacing, 0 <= value < 1"));
                    }
                }
                params.origin = o;
                i += 4;
            }
            "orient" => {
                let d = args.choice(i + 1, "orient direction", &["x", "y", "z"])?;
                params.orient[d] = int3(args, i + 2, "an integer orient component")?;
                i += 5;
            }
            "spacing" => {
                let s = vec3(args, i + 1, "a lattice spacing")?;
                for d in 0..3 {
                    if s[d] <= 0.0 {
                        return Err(args
                            .error_at(
                                i + 1 + d,
                                format!("lattice spacing {} is not positive", s[d]),
                            )
                            .expected("spacings > 0, in unit-cell lengths"));
                    }
                }
                params.spacing = Some(s);
                i += 4;
            }
            "basis" => {
                let b = vec3(args, i + 1, "a basis coordinate")?;
                for d in 0..3 {
                    if !(b[d] >= 0.0 && b[d] < 1.0) {
                        return Err(args
                            .error_at(
                                i + 1 + d,
                                format!("basis coordinate {} is not in [0, 1)", b[d]),
                            )
                            .expected("fractions of the unit cell, 0 <= value < 1"));
                    }
                }
                basis.push(b);
                i += 4;
            }
            name => {
                let v = vec3(args, i + 1, "a cell vector component")?;
                a[usize::from(name.as_bytes()[1] - b'1')] = v;
                i += 4;
            }
        }
    }
    if custom {
        if basis.is_empty() {
            return Err(args
                .error_at(0, "a custom lattice needs at least one basis point")
                .hint("add basis 0 0 0 (and more basis points as needed)"));
        }
        params.style = LatticeStyle::Custom(CustomCell { a, basis });
    }
    let lattice = Lattice::new(&params).map_err(|m| {
        let at = if m.contains("orient") {
            seen[1]
        } else if m.contains("spacing") {
            seen[2]
        } else if m.contains("basis") {
            seen[6]
        } else if m.contains("a1") || m.contains("cell") {
            seen[3].or(seen[4]).or(seen[5])
        } else if m.contains("origin") {
            seen[0]
        } else {
            None
        };
        args.error_at(at.unwrap_or(0), m)
            .hint("see docs/commands/lattice.md for the rules of each keyword")
    })?;
    sim.console.line(&format!(
        "Lattice spacing in x,y,z = {}",
        fmt_vec(&lattice.spacings())
    ));
    sim.system.lattice = lattice;
    Ok(())
}
