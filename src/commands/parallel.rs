//! Commands of the parallel run: `processors`, `balance`, `comm_modify`,
//! and `write_state` (the tag-sorted particle state of all ranks, with a
//! hash, to compare runs bit for bit).

use super::args::Args;
use super::atom_util::require_box;
use super::CommandEntry;
use crate::comm::balance::{imbalance, shift_splits};
use crate::input::diagnostics::Result;
use crate::simulation::Simulation;
use std::io::Write;

/// `processors Px Py Pz`.
pub const PROCESSORS: CommandEntry = CommandEntry {
    name: "processors",
    usage: "processors Px Py Pz  (each a count or *)",
    summary: "choose the grid of MPI ranks over the box (before create_box)",
    run: processors,
};

/// `balance thresh shift dimstr Niter stopthresh`.
pub const BALANCE: CommandEntry = CommandEntry {
    name: "balance",
    usage: "balance THRESH shift DIMSTR NITER STOPTHRESH [out FILE]",
    summary: "move the cuts between sub-boxes so that ranks own similar atom counts",
    run: balance,
};

/// `comm_modify keyword value ...`.
pub const COMM_MODIFY: CommandEntry = CommandEntry {
    name: "comm_modify",
    usage: "comm_modify [mode single] [cutoff X] [vel yes|no]",
    summary: "halo settings: the halo cutoff (at least the pair cutoff plus skin)",
    run: comm_modify,
};

/// `write_state FILE|none`.
pub const WRITE_STATE: CommandEntry = CommandEntry {
    name: "write_state",
    usage: "write_state FILE|none",
    summary: "print a hash of the tag-sorted positions, velocities, densities and stresses (and write them)",
    run: write_state,
};

fn processors(sim: &mut Simulation, args: &Args) -> Result<()> {
    args.count(3, 3)?;
    if sim.system.domain.is_some() {
        return Err(args
            .error("processors must come before the box is created")
            .hint("move processors above create_box"));
    }
    let mut grid = [None; 3];
    for (d, g) in grid.iter_mut().enumerate() {
        if args.text(d) == Some("*") {
            continue;
        }
        let n = args.int(d, "a rank count or *")?;
        if n < 1 {
            return Err(args
                .error_at(d, format!("rank count must be at least 1, got {n}"))
                .expected("a count >= 1 or *"));
        }
        *g = Some(n as usize);
    }
    let size = sim.engine.comm.size();
    let fixed: usize = grid.iter().flatten().product();
    if !size.is_multiple_of(fixed) || (grid.iter().all(Option::is_some) && fixed != size) {
        return Err(args
            .error(format!(
                "the grid does not fit the {size} rank{} of this run",
                if size == 1 { "" } else { "s" }
            ))
            .expected(format!(
                "counts whose product is {size} (or divides it, with *)"
            )));
    }
    sim.engine.comm.set_grid(grid);
    Ok(())
}

/// Parses `DIMSTR` (letters x, y, z, each at most once).
fn dims_of(args: &Args, i: usize, dimension: usize) -> Result<Vec<usize>> {
    let text = args.str(i, "dimensions such as x, xy or xyz")?;
    let mut dims = Vec::new();
    for c in text.chars() {
        let d = match c {
            'x' => 0,
            'y' => 1,
            'z' if dimension == 3 => 2,
            _ => {
                return Err(args
                    .error_at(i, format!("'{text}' is not a set of dimensions"))
                    .expected(if dimension == 3 {
                        "letters of xyz"
                    } else {
                        "letters of xy (2d)"
                    }))
            }
        };
        if dims.contains(&d) {
            return Err(args
                .error_at(i, format!("dimension {c} repeated in '{text}'"))
                .expected("each of x, y, z at most once"));
        }
        dims.push(d);
    }
    Ok(dims)
}

/// The arguments of the shift style from `first` (`DIMSTR NITER
/// STOPTHRESH`), shared with `fix balance`.
pub fn shift_arguments(args: &Args, first: usize, dimension: usize) -> Result<Vec<usize>> {
    let dims = dims_of(args, first, dimension)?;
    let niter = args.int(first + 1, "the iteration count")?;
    if niter < 1 {
        return Err(args
            .error_at(
                first + 1,
                format!("iterations must be at least 1, got {niter}"),
            )
            .expected("Niter >= 1"));
    }
    let stop = args.f64(first + 2, "the stopping threshold")?;
    if stop < 1.0 {
        return Err(args
            .error_at(
                first + 2,
                format!("stopthresh must be at least 1.0, got {stop}"),
            )
            .expected("a ratio of max to average >= 1.0"));
    }
    Ok(dims)
}

fn balance(sim: &mut Simulation, args: &Args) -> Result<()> {
    args.count(5, 7)?;
    require_box(sim, args)?;
    let thresh = args.f64(0, "the imbalance threshold")?;
    if thresh < 1.0 {
        return Err(args
            .error_at(0, format!("thresh must be at least 1.0, got {thresh}"))
            .expected("a ratio of max to average atoms per rank >= 1.0"));
    }
    args.choice(1, "balance style", &["shift"])
        .map_err(|e| e.hint("talus balances with the shift style"))?;
    let dims = shift_arguments(args, 2, sim.system.dimension)?;
    if args.len() > 5 {
        args.choice(5, "balance keyword", &["out"])?;
        args.str(6, "a file name")?;
    }
    let Some(domain) = sim.system.domain.clone() else {
        return Ok(());
    };
    let comm = &mut sim.engine.comm;
    let atoms = &mut sim.system.atoms;
    let locate = |e: crate::comm::CommError| args.error(e.to_string());
    comm.setup(&domain).map_err(locate)?;
    comm.redistribute(atoms, &domain).map_err(locate)?;
    let before = imbalance(comm.as_ref(), atoms.nlocal);
    if before > thresh {
        let splits = shift_splits(comm.as_ref(), atoms, &domain, &dims);
        comm.set_splits(Some(splits));
        comm.setup(&domain).map_err(locate)?;
        comm.redistribute(atoms, &domain).map_err(locate)?;
    }
    let after = imbalance(comm.as_ref(), atoms.nlocal);
    sim.engine.invalidate();
    sim.console.line(&format!(
        "Balancing ...\n  initial/final maximal imbalance factor = {before:.6} {after:.6}"
    ));
    if let Some(d) = sim.engine.comm.decomposition() {
        for (k, axis) in ["x", "y", "z"].iter().enumerate() {
            let cuts: Vec<String> = d.splits()[k].iter().map(|c| format!("{c:.6}")).collect();
            sim.console
                .line(&format!("  {axis} cuts: {}", cuts.join(" ")));
        }
    }
    Ok(())
}

fn comm_modify(sim: &mut Simulation, args: &Args) -> Result<()> {
    args.count(2, usize::MAX)?;
    let mut i = 0;
    while i < args.len() {
        match args.choice(i, "comm_modify keyword", &["mode", "cutoff", "vel"])? {
            0 => {
                args.choice(i + 1, "comm mode", &["single"])
                    .map_err(|e| e.hint("talus has one cutoff for all types (mode single)"))?;
            }
            1 => {
                let c = args.f64(i + 1, "the halo cutoff")?;
                if c < 0.0 {
                    return Err(args
                        .error_at(i + 1, format!("cutoff must be >= 0, got {c}"))
                        .expected("a distance >= 0"));
                }
                sim.engine.ghost_cutoff = Some(c);
                sim.engine.invalidate();
            }
            _ => {
                // Halo velocities are always refreshed (the SPH passes need
                // them): yes and no are both accepted.
                args.yes_no(i + 1, "yes or no")?;
            }
        }
        i += 2;
    }
    if args.len() % 2 == 1 {
        args.word(args.len(), "a value")?;
    }
    Ok(())
}

/// Bits of the tag-sorted state: tag, x, v, rho and stress of every atom.
const STATE_FIELDS: usize = 1 + 3 + 3 + 1 + 9;

fn write_state(sim: &mut Simulation, args: &Args) -> Result<()> {
    args.count(1, 1)?;
    require_box(sim, args)?;
    let path = args.str(0, "a file name or none")?.to_string();
    let a = &sim.system.atoms;
    let mut mine = Vec::with_capacity(a.nlocal * STATE_FIELDS);
    for i in 0..a.nlocal {
        mine.push(a.tag[i] as f64);
        mine.extend_from_slice(a.x[i].as_slice());
        mine.extend_from_slice(a.v[i].as_slice());
        mine.push(a.rho[i]);
        mine.extend_from_slice(a.stress[i].as_slice());
    }
    let all = sim.engine.comm.allgather(&mine);
    if !sim.console.writer {
        return Ok(());
    }
    let mut rows: Vec<&[f64]> = all.chunks_exact(STATE_FIELDS).collect();
    rows.sort_by(|p, q| p[0].total_cmp(&q[0]));
    // FNV-1a over the bits of every value, row by row.
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for v in rows.iter().flat_map(|r| r.iter()) {
        for b in v.to_bits().to_le_bytes() {
            hash = (hash ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
        }
    }
    sim.console.line(&format!(
        "State hash {hash:016x} of {} atoms (tag, x, v, rho, stress)",
        rows.len()
    ));
    if path != "none" {
        let write = || -> std::io::Result<()> {
            let mut f = std::io::BufWriter::new(std::fs::File::create(&path)?);
            writeln!(
                f,
                "# tag x y z vx vy vz rho sxx syx szx sxy syy szy sxz syz szz"
            )?;
            for r in &rows {
                let cols: Vec<String> = r[1..].iter().map(|v| format!("{v:e}")).collect();
                writeln!(f, "{} {}", r[0] as i64, cols.join(" "))?;
            }
            f.flush()
        };
        write().map_err(|e| args.error_at(0, format!("cannot write '{path}': {e}")))?;
    }
    Ok(())
}
