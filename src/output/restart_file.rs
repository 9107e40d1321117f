//! Restart files in HDF5 (feature `hdf5`): [`write`] stores a
//! [`RestartData`] atomically, [`read`] loads one and checks it.
//!
//! Layout (attributes with `+`):
//! ```text
//! /                +format = "talus restart", +version = 1, +writer (talus version)
//! /system          +units, +atom_style, +dimension, +boundary ("pp pp ff"), +ntypes,
//!                  +step, +time, +dt, +atom_modify_id, +atom_modify_map ("" none),
//!                  +atom_modify_sort_every, +atom_modify_sort_binsize
//!        /mass         float64 [ntypes] (0 where unset), /mass_set int64 [ntypes]
//!        /box/{lo, hi, min_lo, min_hi, margin}   float64 [3]
//!        /groups       +names [32] ("" for a free bit)
//!        /rng          float64 [*]   (states of the formula generators)
//! /pair            +count; /pair/<k> +words: command k (0: pair_style, then pair_coeff)
//! /fixes/<k>       +id, +style; reals float64 [*], ints int64 [*]   (k = fix order)
//! /atoms/<field>   int64 or float64 [N] or [N][width], atoms sorted by tag
//! ```
//! Numbers are stored in their native binary form, so a restart is exact.
//!
//! # Atomic replacement
//! The file is written under a temporary name in the same directory,
//! closed, synced to disk and then renamed over the target: a crash in the
//! middle never leaves a half-written file under the target's name, and
//! the previous file of that name stays intact until the rename.

use std::path::{Path, PathBuf};

use hdf5::types::{TypeDescriptor, VarLenUnicode};
use hdf5::{Dataset, File, Group, H5Type, Location};
use nalgebra::Vector3;

use super::restart::{RestartData, SavedFix, FORMAT, FORMAT_VERSION};
use crate::run::FixState;
use crate::system::atoms::Column;
use crate::system::domain::BoxState;
use crate::system::AtomModify;

/// Writes `data` to `path`, atomically (temporary file, sync, rename).
pub fn write(path: &Path, data: &RestartData) -> Result<(), String> {
    let tmp = temporary_name(path)?;
    let result = write_file(&tmp, data)
        .map_err(|e| e.to_string())
        .and_then(|()| sync(&tmp))
        .and_then(|()| {
            std::fs::rename(&tmp, path)
                .map_err(|e| format!("cannot rename {} to it: {e}", tmp.display()))
        });
    if result.is_err() {
        std::fs::remove_file(&tmp).ok();
    }
    result.map_err(|e| format!("cannot write restart file '{}': {e}", path.display()))
}

/// Reads and checks the restart file `path`.
pub fn read(path: &Path) -> Result<RestartData, String> {
    let name = path.display();
    if !path.is_file() {
        return Err(format!("restart file '{name}' does not exist"));
    }
    let file = File::open(path).map_err(|e| {
        format!("cannot open restart file '{name}': not an HDF5 file, or damaged ({e})")
    })?;
    read_file(&file).map_err(|e| format!("restart file '{name}' is not a valid talus restart: {e}"))
}

fn temporary_name(path: &Path) -> Result<PathBuf, String> {
    let file = path
        .file_name()
        .and_then(|f| f.to_str())
        .ok_or_else(|| format!("'{}' is not a file name", path.display()))?;
    Ok(path.with_file_name(format!(".{file}.tmp{}", std::process::id())))
}

fn sync(path: &Path) -> Result<(), String> {
    std::fs::File::open(path)
        .and_then(|f| f.sync_all())
        .map_err(|e| format!("cannot sync {}: {e}", path.display()))
}

fn write_file(path: &Path, d: &RestartData) -> hdf5::Result<()> {
    let file = File::create(path)?;
    str_attr(&file, "format", FORMAT)?;
    scalar_attr(&file, "version", FORMAT_VERSION)?;
    str_attr(&file, "writer", &d.writer)?;

    let sys = file.create_group("system")?;
    str_attr(&sys, "units", &d.units)?;
    str_attr(&sys, "atom_style", &d.atom_style)?;
    scalar_attr(&sys, "dimension", d.domain.dimension as i64)?;
    str_attr(&sys, "boundary", &boundary_text(&d.domain))?;
    scalar_attr(&sys, "ntypes", d.ntypes as i64)?;
    scalar_attr(&sys, "step", d.step as i64)?;
    scalar_attr(&sys, "time", d.time)?;
    scalar_attr(&sys, "dt", d.dt)?;
    let am = &d.atom_modify;
    scalar_attr(&sys, "atom_modify_id", i64::from(am.id))?;
    str_attr(&sys, "atom_modify_map", am.map.as_deref().unwrap_or(""))?;
    scalar_attr(&sys, "atom_modify_sort_every", am.sort_every as i64)?;
    scalar_attr(&sys, "atom_modify_sort_binsize", am.sort_binsize)?;
    let masses: Vec<f64> = d.type_mass.iter().map(|m| m.unwrap_or(0.0)).collect();
    let set: Vec<i64> = d.type_mass.iter().map(|m| i64::from(m.is_some())).collect();
    dataset(&sys, "mass", &masses, 1)?;
    dataset(&sys, "mass_set", &set, 1)?;
    let bx = sys.create_group("box")?;
    let b = &d.domain;
    for (name, v) in [
        ("lo", b.lo),
        ("hi", b.hi),
        ("min_lo", b.min_lo),
        ("min_hi", b.min_hi),
        ("margin", b.margin),
    ] {
        dataset(&bx, name, v.as_slice(), 1)?;
    }
    let names: Vec<&str> = d
        .groups
        .iter()
        .map(|g| g.as_deref().unwrap_or(""))
        .collect();
    let groups = sys.create_group("groups")?;
    str_array_attr(&groups, "names", &names)?;
    dataset(&sys, "rng", &d.rng, 1)?;

    let pair = file.create_group("pair")?;
    scalar_attr(&pair, "count", d.pair.len() as i64)?;
    for (k, words) in d.pair.iter().enumerate() {
        let words: Vec<&str> = words.iter().map(String::as_str).collect();
        let g = pair.create_group(&k.to_string())?;
        str_array_attr(&g, "words", &words)?;
    }

    let fixes = file.create_group("fixes")?;
    for (k, f) in d.fixes.iter().enumerate() {
        let g = fixes.create_group(&k.to_string())?;
        str_attr(&g, "id", &f.id)?;
        str_attr(&g, "style", &f.style)?;
        dataset(&g, "reals", &f.state.reals, 1)?;
        dataset(&g, "ints", &f.state.ints, 1)?;
    }

    let atoms = file.create_group("atoms")?;
    for (name, c) in &d.atoms {
        match c {
            Column::Int { width, data } => dataset(&atoms, name, data, *width)?,
            Column::Real { width, data } => dataset(&atoms, name, data, *width)?,
        }
    }
    file.close()
}

fn read_file(file: &File) -> Result<RestartData, String> {
    fn h(what: &str) -> impl Fn(hdf5::Error) -> String + '_ {
        move |e| format!("{what}: {e}")
    }
    let format: String = read_str(file, "format").map_err(h("no format attribute"))?;
    if format != FORMAT {
        return Err(format!("its format is '{format}', expected '{FORMAT}'"));
    }
    let version: i64 = read_scalar(file, "version").map_err(h("version"))?;
    if version != FORMAT_VERSION {
        return Err(format!(
            "it has layout version {version}; this talus reads version {FORMAT_VERSION}"
        ));
    }
    let writer = read_str(file, "writer").map_err(h("writer"))?;
    let sys = file.group("system").map_err(h("/system"))?;
    let count =
        |v: i64, what: &str| usize::try_from(v).map_err(|_| format!("{what} {v} is not a count"));
    let dimension = count(
        read_scalar(&sys, "dimension").map_err(h("dimension"))?,
        "dimension",
    )?;
    let boundary = parse_boundary(&read_str(&sys, "boundary").map_err(h("boundary"))?)?;
    let ntypes = count(read_scalar(&sys, "ntypes").map_err(h("ntypes"))?, "ntypes")?;
    let step = read_scalar::<i64>(&sys, "step").map_err(h("step"))?;
    let step = u64::try_from(step).map_err(|_| format!("step {step} is negative"))?;
    let masses: Vec<f64> = read_1d(&sys, "mass")?;
    let set: Vec<i64> = read_1d(&sys, "mass_set")?;
    if masses.len() != ntypes || set.len() != ntypes {
        return Err(format!("the masses do not match the {ntypes} atom types"));
    }
    let bx = sys.group("box").map_err(h("/system/box"))?;
    let v3 = |name: &str| -> Result<Vector3<f64>, String> {
        let v: Vec<f64> = read_1d(&bx, name)?;
        (v.len() == 3)
            .then(|| Vector3::new(v[0], v[1], v[2]))
            .ok_or_else(|| format!("box '{name}' has {} values, expected 3", v.len()))
    };
    let domain = BoxState {
        lo: v3("lo")?,
        hi: v3("hi")?,
        min_lo: v3("min_lo")?,
        min_hi: v3("min_hi")?,
        margin: v3("margin")?,
        dimension,
        boundary,
    };
    let map = read_str(&sys, "atom_modify_map").map_err(h("atom_modify_map"))?;
    let atom_modify = AtomModify {
        id: read_scalar::<i64>(&sys, "atom_modify_id").map_err(h("atom_modify_id"))? != 0,
        map: (!map.is_empty()).then_some(map),
        sort_every: read_scalar::<i64>(&sys, "atom_modify_sort_every")
            .map_err(h("atom_modify_sort_every"))? as u64,
        sort_binsize: read_scalar(&sys, "atom_modify_sort_binsize")
            .map_err(h("atom_modify_sort_binsize"))?,
    };
    let groups = sys
        .group("groups")
        .and_then(|g| g.attr("names"))
        .and_then(|a| a.read_raw::<VarLenUnicode>())
        .map_err(h("group names"))?
        .iter()
        .map(|n| (!n.is_empty()).then(|| n.as_str().to_string()))
        .collect();

    let pair_group = file.group("pair").map_err(h("/pair"))?;
    let npair = count(
        read_scalar(&pair_group, "count").map_err(h("pair count"))?,
        "pair count",
    )?;
    let pair = (0..npair)
        .map(|k| {
            pair_group
                .group(&k.to_string())
                .and_then(|g| g.attr("words"))
                .and_then(|a| a.read_raw::<VarLenUnicode>())
                .map(|w| w.iter().map(|s| s.as_str().to_string()).collect())
                .map_err(h("pair command"))
        })
        .collect::<Result<Vec<Vec<String>>, String>>()?;

    let fix_group = file.group("fixes").map_err(h("/fixes"))?;
    let nfix = fix_group.member_names().map_err(h("/fixes"))?.len();
    let fixes = (0..nfix)
        .map(|k| {
            let g = fix_group.group(&k.to_string()).map_err(h("fix state"))?;
            Ok(SavedFix {
                id: read_str(&g, "id").map_err(h("fix id"))?,
                style: read_str(&g, "style").map_err(h("fix style"))?,
                state: FixState {
                    reals: read_1d(&g, "reals")?,
                    ints: read_1d(&g, "ints")?,
                },
            })
        })
        .collect::<Result<Vec<_>, String>>()?;

    let atom_group = file.group("atoms").map_err(h("/atoms"))?;
    let mut atoms = Vec::new();
    for name in atom_group.member_names().map_err(h("/atoms"))? {
        let ds = atom_group.dataset(&name).map_err(h("per-atom field"))?;
        atoms.push((name.clone(), read_column(&ds, &name)?));
    }
    Ok(RestartData {
        writer,
        units: read_str(&sys, "units").map_err(h("units"))?,
        atom_style: read_str(&sys, "atom_style").map_err(h("atom_style"))?,
        atom_modify,
        domain,
        ntypes,
        type_mass: masses
            .iter()
            .zip(&set)
            .map(|(&m, &s)| (s != 0).then_some(m))
            .collect(),
        groups,
        step,
        time: read_scalar(&sys, "time").map_err(h("time"))?,
        dt: read_scalar(&sys, "dt").map_err(h("dt"))?,
        pair,
        rng: read_1d(&sys, "rng")?,
        fixes,
        atoms,
    })
}

fn boundary_text(b: &BoxState) -> String {
    b.boundary
        .iter()
        .map(|f| {
            f.iter()
                .map(|&x| super::restart::boundary_letter(x))
                .collect::<String>()
        })
        .collect::<Vec<_>>()
        .join(" ")
}

fn parse_boundary(text: &str) -> Result<[[crate::system::domain::Boundary; 2]; 3], String> {
    let bad = || format!("invalid boundary '{text}'");
    let dims: Vec<&str> = text.split(' ').collect();
    if dims.len() != 3 {
        return Err(bad());
    }
    let mut out = [[crate::system::domain::Boundary::Periodic; 2]; 3];
    for (d, w) in dims.iter().enumerate() {
        let letters: Vec<char> = w.chars().collect();
        if letters.len() != 2 {
            return Err(bad());
        }
        for f in 0..2 {
            out[d][f] = super::restart::boundary_of(letters[f]).ok_or_else(bad)?;
        }
    }
    Ok(out)
}

fn read_column(ds: &Dataset, name: &str) -> Result<Column, String> {
    let h = |e: hdf5::Error| format!("per-atom field '{name}': {e}");
    let shape = ds.shape();
    let width = match shape.as_slice() {
        [_] => 1,
        [_, w] => *w,
        _ => return Err(format!("per-atom field '{name}' has shape {shape:?}")),
    };
    let n = shape[0];
    let ty = ds.dtype().and_then(|t| t.to_descriptor()).map_err(h)?;
    Ok(match ty {
        TypeDescriptor::Integer(_) => Column::Int {
            width,
            data: read_all(ds, n * width).map_err(h)?,
        },
        TypeDescriptor::Float(_) => Column::Real {
            width,
            data: read_all(ds, n * width).map_err(h)?,
        },
        other => return Err(format!("per-atom field '{name}' has type {other:?}")),
    })
}

fn read_all<T: H5Type>(ds: &Dataset, n: usize) -> hdf5::Result<Vec<T>> {
    if n == 0 {
        return Ok(Vec::new());
    }
    ds.read_raw()
}

fn read_1d<T: H5Type>(g: &Group, name: &str) -> Result<Vec<T>, String> {
    let ds = g.dataset(name).map_err(|e| format!("'{name}': {e}"))?;
    let n = ds.size();
    read_all(&ds, n).map_err(|e| format!("'{name}': {e}"))
}

/// A `[n]` (width 1) or `[n][width]` dataset of `data`.
fn dataset<T: H5Type>(g: &Group, name: &str, data: &[T], width: usize) -> hdf5::Result<()> {
    let n = data.len() / width.max(1);
    let builder = g.new_dataset::<T>();
    let ds = if width == 1 {
        builder.shape([n]).create(name)?
    } else {
        builder.shape([n, width]).create(name)?
    };
    if !data.is_empty() {
        ds.write_raw(data)?;
    }
    Ok(())
}

fn vlen(text: &str) -> hdf5::Result<VarLenUnicode> {
    text.parse::<VarLenUnicode>()
        .map_err(|e| hdf5::Error::from(format!("string {text:?} not storable: {e}")))
}

fn str_attr(loc: &Location, name: &str, value: &str) -> hdf5::Result<()> {
    loc.new_attr::<VarLenUnicode>()
        .create(name)?
        .write_scalar(&vlen(value)?)
}

fn str_array_attr(loc: &Location, name: &str, values: &[&str]) -> hdf5::Result<()> {
    let texts = values
        .iter()
        .map(|v| vlen(v))
        .collect::<hdf5::Result<Vec<_>>>()?;
    let a = loc
        .new_attr::<VarLenUnicode>()
        .shape(values.len())
        .create(name)?;
    if !texts.is_empty() {
        a.write(&texts[..])?;
    }
    Ok(())
}

fn scalar_attr<T: H5Type>(loc: &Location, name: &str, value: T) -> hdf5::Result<()> {
    loc.new_attr::<T>().create(name)?.write_scalar(&value)
}

fn read_scalar<T: H5Type>(loc: &Location, name: &str) -> hdf5::Result<T> {
    loc.attr(name)?.read_scalar()
}

fn read_str(loc: &Location, name: &str) -> hdf5::Result<String> {
    Ok(read_scalar::<VarLenUnicode>(loc, name)?
        .as_str()
        .to_string())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::xdmf::checks::serial;
    use crate::system::atoms::{Atoms, NewAtom};
    use crate::system::domain::{Boundary, Domain};

    fn data(step: u64) -> RestartData {
        let mut atoms = Atoms::default();
        for tag in [3, 1, 2] {
            atoms.push_local(NewAtom {
                tag,
                kind: 1,
                x: Vector3::new(0.1 * tag as f64, 0.2, 0.3),
                mass: 1.0,
                rho: 1000.0,
            });
        }
        let order = [1, 2, 0];
        let b = [
            [Boundary::Periodic; 2],
            [Boundary::Fixed, Boundary::ShrinkMin],
            [Boundary::Shrink; 2],
        ];
        let domain = Domain::new(Vector3::zeros(), Vector3::new(1.0, 1.0, 1.0), 3, b).unwrap();
        let mut groups = vec![None; crate::system::groups::MAX_GROUPS];
        groups[0] = Some("all".into());
        groups[3] = Some("grains".into());
        RestartData {
            writer: "test".into(),
            units: "si".into(),
            atom_style: "sph".into(),
            atom_modify: AtomModify::default(),
            domain: domain.state(),
            ntypes: 2,
            type_mass: vec![Some(0.5), None],
            groups,
            step,
            time: 0.1 + 0.2,
            dt: 1e-4,
            pair: vec![vec![
                "pair_style".into(),
                "sph/granular".into(),
                "0.012".into(),
            ]],
            rng: vec![0.25; 3],
            fixes: vec![SavedFix {
                id: "dt".into(),
                style: "dt/sph".into(),
                state: FixState {
                    reals: vec![],
                    ints: vec![-1, 7],
                },
            }],
            atoms: atoms
                .columns(&order)
                .into_iter()
                .map(|(n, c)| (n.to_string(), c))
                .collect(),
        }
    }

    fn scratch(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("talus-rf-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn a_file_reads_back_equal_to_what_was_written() {
        let _serial = serial();
        let dir = scratch("round");
        let path = dir.join("r.h5");
        let d = data(42);
        write(&path, &d).expect("write");
        let mut back = read(&path).expect("read");
        // Columns come back in the file's (alphabetical) order.
        back.atoms.sort_by(|a, b| a.0.cmp(&b.0));
        let mut want = d.clone();
        want.atoms.sort_by(|a, b| a.0.cmp(&b.0));
        assert_eq!(back, want);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_failed_write_keeps_the_previous_file_and_leaves_no_temporary() {
        let _serial = serial();
        let dir = scratch("atomic");
        let path = dir.join("r.h5");
        write(&path, &data(100)).expect("first write");
        // A group name HDF5 cannot store makes the write fail half-way.
        let mut bad = data(200);
        bad.groups[5] = Some("a\0b".into());
        let err = write(&path, &bad).unwrap_err();
        assert!(err.contains("cannot write restart file"), "{err}");
        assert_eq!(read(&path).expect("previous file intact").step, 100);
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, [std::ffi::OsString::from("r.h5")]);
        std::fs::remove_dir_all(&dir).ok();
    }
}
