//! The `set` command: per-atom values of selected atoms.

use super::args::Args;
use super::atom_util::{
    group_bit, parse_bounds, region, require_box, type_range, unknown_keyword, value_arg,
    wrap_and_check, Value,
};
use super::CommandEntry;
use crate::input::diagnostics::Result;
use crate::simulation::Simulation;

/// `set STYLE ID KEYWORD VALUE ...`.
pub const SET: CommandEntry = CommandEntry {
    name: "set",
    usage: "set atom|type|group|region ID KEYWORD VALUE ...  (keywords: type mass density sph/rho sph/e sph/cv x y z vx vy vz image)",
    summary: "set per-atom values (type, mass, SPH density and energy, position, velocity, image) of selected atoms",
    run: set,
};

const KEYWORDS: &[&str] = &[
    "type", "mass", "density", "sph/rho", "sph/e", "sph/cv", "x", "y", "z", "vx", "vy", "vz",
    "image",
];

fn set(sim: &mut Simulation, args: &Args) -> Result<()> {
    args.count(4, usize::MAX)?;
    require_box(sim, args)?;
    let style = args.choice(0, "set style", &["atom", "type", "group", "region", "mol"])?;
    sim.system.atoms.truncate_halo();
    let n = sim.system.atoms.nlocal;
    let selected: Vec<usize> = match style {
        0 => {
            let text = args.str(1, "an atom ID or a range of IDs")?;
            let (lo, hi) = parse_bounds(text, 1, i64::MAX).map_err(|m| {
                args.error_at(1, m)
                    .expected("an atom ID, or a range such as 1*10, 5* or *")
            })?;
            let a = &sim.system.atoms;
            (0..n).filter(|&i| (lo..=hi).contains(&a.tag[i])).collect()
        }
        1 => {
            let (lo, hi) = type_range(sim, args, 1)?;
            let a = &sim.system.atoms;
            (0..n).filter(|&i| (lo..=hi).contains(&a.kind[i])).collect()
        }
        2 => {
            let bit = group_bit(sim, args, 1)?;
            let a = &sim.system.atoms;
            (0..n).filter(|&i| a.mask[i] & bit != 0).collect()
        }
        3 => {
            let r = region(sim, args, 1)?;
            let a = &sim.system.atoms;
            (0..n).filter(|&i| r.contains(&a.x[i])).collect()
        }
        _ => {
            return Err(args
                .error_at(
                    0,
                    "set mol needs molecule IDs, which talus atoms do not have",
                )
                .expected("atom, type, group or region"))
        }
    };
    sim.console.line("Setting atom values ...");
    // Values are checked on the ranks that own the selected atoms: agree on
    // the outcome before the counts are summed over ranks.
    let mut counts = Vec::new();
    let applied = apply(sim, args, &selected, &mut counts).map_err(|e| e.in_command("set"));
    sim.agree(applied)?;
    for (count, key) in counts {
        report(sim, count, key);
    }
    Ok(())
}

/// Applies the keywords from argument 2 to the `selected` atoms; records
/// (atoms set, keyword) for each keyword.
fn apply(
    sim: &mut Simulation,
    args: &Args,
    selected: &[usize],
    counts: &mut Vec<(usize, &'static str)>,
) -> Result<()> {
    let mut moved = false;
    let mut i = 2;
    while i < args.len() {
        let k = args
            .choice(i, "set keyword", KEYWORDS)
            .map_err(|_| unknown_keyword(args, i, KEYWORDS))?;
        let key = KEYWORDS[k];
        if key == "image" {
            let mut flags = [None; 3];
            for (d, flag) in flags.iter_mut().enumerate() {
                if args.str(i + 1 + d, "an image flag or NULL")? == "NULL" {
                    continue;
                }
                let f = args.int(i + 1 + d, "an image flag")?;
                let f = i32::try_from(f).map_err(|_| {
                    args.error_at(i + 1 + d, format!("image flag {f} is too large"))
                        .expected("an integer of 32 bits")
                })?;
                let periodic = sim
                    .system
                    .domain
                    .as_ref()
                    .is_some_and(|dm| dm.is_periodic(d));
                if f != 0 && !periodic {
                    return Err(args
                        .error_at(
                            i + 1 + d,
                            format!("image flag {f} in a non-periodic dimension"),
                        )
                        .expected(
                            "0 or NULL: image flags count box lengths of periodic dimensions",
                        ));
                }
                *flag = Some(f);
            }
            let a = &mut sim.system.atoms;
            for &j in selected {
                for (d, flag) in flags.iter().enumerate() {
                    if let Some(f) = flag {
                        a.image[j][d] = *f;
                    }
                }
            }
            counts.push((selected.len(), KEYWORDS[k]));
            i += 4;
            continue;
        }
        let value = value_arg(sim, args, i + 1, "a value", false, true)?;
        for &j in selected {
            let v = value.at(j, 1.0);
            check_value(sim, args, i + 1, key, v).map_err(|e| match value {
                Value::PerAtom(_) => {
                    let tag = sim.system.atoms.tag[j];
                    e.hint(format!("the variable gives {v} for atom {tag}"))
                }
                _ => e,
            })?;
            let a = &mut sim.system.atoms;
            match key {
                "type" => a.kind[j] = v as u32,
                "mass" | "density" => a.mass[j] = v,
                "sph/rho" => a.rho[j] = v,
                "sph/e" => a.esph[j] = v,
                "sph/cv" => a.cv[j] = v,
                "x" => a.x[j].x = v,
                "y" => a.x[j].y = v,
                "z" => a.x[j].z = v,
                "vx" => a.v[j].x = v,
                "vy" => a.v[j].y = v,
                _ => a.v[j].z = v,
            }
        }
        moved |= matches!(key, "x" | "y" | "z");
        counts.push((selected.len(), KEYWORDS[k]));
        i += 2;
    }
    if moved {
        wrap_and_check(sim, args, 0, None)?;
    }
    Ok(())
}

fn report(sim: &mut Simulation, count: usize, key: &str) {
    let count = sim.engine.comm.allreduce_sum(count as f64);
    sim.console
        .line(&format!("  {count} settings made for {key}"));
}

fn check_value(sim: &Simulation, args: &Args, i: usize, key: &str, v: f64) -> Result<()> {
    let bad = |what: &str| {
        Err(args
            .error_at(i, format!("invalid {key} value {v}"))
            .expected(what.to_string()))
    };
    match key {
        "type" => {
            let n = sim.system.ntypes as f64;
            if v.fract() != 0.0 || v < 1.0 || v > n {
                return bad(&format!("an atom type between 1 and {n}"));
            }
        }
        "mass" | "density" if v <= 0.0 => return bad("a value > 0"),
        "sph/rho" if v < 0.0 => return bad("a density >= 0"),
        "z" | "vz" if sim.system.dimension == 2 && v != 0.0 => {
            return bad("0 in a 2d simulation");
        }
        _ => {}
    }
    Ok(())
}
