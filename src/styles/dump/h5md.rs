//! `dump ID GROUP h5md N FILE.h5 KEYWORD ...`: H5MD 1.1 trajectories with
//! the group names of LAMMPS's `dump h5md` (`/particles/<GROUP>/position`,
//! `velocity`, `force`, `species`, `image`, plus `id` and the box), an
//! XDMF sidecar `FILE.xmf` for ParaView, and talus's per-atom extras with
//! their units: `rho`, `pressure`, `mu`, `beta`, `strain_rate`, `mass`,
//! `stress` (3 x 3) and any per-atom `c_ID`, `c_ID[i]` (element `c_ID_i`),
//! `v_name`.
//! Written by [`crate::output::h5md::H5mdWriter`] (flushed after every
//! frame, atoms sorted by tag); see docs/commands/dump_h5md.md.

use super::registry::{DumpArgs, DumpStyleEntry, FIRST};
use crate::input::diagnostics::Result;
use crate::run::monitor::Quantity;
use crate::run::Dump;

/// The registry entry.
pub const ENTRY: DumpStyleEntry = DumpStyleEntry {
    name: "h5md",
    usage: "dump ID GROUP h5md N FILE.h5 [position] [image] [velocity] [force] [species] [author NAME] [box yes] [rho] [pressure] [mu] [beta] [strain_rate] [mass] [stress] [c_ID] [c_ID[i]] [v_name] ...",
    summary: "H5MD 1.1 trajectory (HDF5) with an XDMF sidecar for ParaView",
    create,
};

/// Per-atom extras by keyword: (keyword, atom attribute, SI unit).
const EXTRAS: [(&str, &str, &str); 8] = [
    ("rho", "rho", "kg m-3"),
    ("pressure", "p", "Pa"),
    ("mu", "mu", ""),
    ("beta", "beta", ""),
    ("strain_rate", "strain_rate", "s-1"),
    ("wall_dist", "wall_dist", "m"),
    ("mass", "mass", "kg"),
    ("stress", "", "Pa"),
];

/// What the dump writes besides position, species and id.
#[derive(Clone, Debug, Default, PartialEq)]
struct Elements {
    velocity: bool,
    force: bool,
    image: bool,
    author: Option<String>,
    /// Extras: (element name, what).
    extras: Vec<(String, Extra)>,
}

/// An extra per-atom element.
#[derive(Clone, Debug, PartialEq)]
enum Extra {
    /// An atom attribute with its SI unit.
    Attribute(&'static str, &'static str),
    /// The stress tensor (Pa in SI).
    Stress,
    /// A per-atom compute or variable (no unit).
    Quantity(Quantity),
}

fn parse(da: &DumpArgs) -> Result<Elements> {
    let a = da.args;
    let mut el = Elements::default();
    let mut i = FIRST;
    while i < a.len() {
        let word = a.str(i, "an H5MD element")?;
        match word {
            "position" | "species" => {}
            "velocity" => el.velocity = true,
            "force" => el.force = true,
            "image" => el.image = true,
            "every" => {
                return Err(a
                    .error_at(
                        i,
                        "sub-intervals (every N after an element) are not supported",
                    )
                    .hint("every element is written with position, every N steps of the dump"))
            }
            "author" => {
                el.author = Some(a.str(i + 1, "an author name")?.to_string());
                i += 1;
            }
            "box" => {
                if !a.yes_no(i + 1, "box")? {
                    return Err(a
                        .error_at(i + 1, "box no is not supported: the box is always written")
                        .expected("box yes"));
                }
                i += 1;
            }
            "file_from" | "create_group" => {
                return Err(a
                    .error_at(
                        i,
                        format!("'{word}' is not supported: each h5md dump writes its own file"),
                    )
                    .hint("define one dump per file"))
            }
            _ => {
                let extra = match EXTRAS.iter().find(|e| e.0 == word) {
                    Some(("stress", _, _)) => Extra::Stress,
                    Some((_, attr, unit)) => Extra::Attribute(attr, unit),
                    None => match super::fields::per_atom_quantity(a, i, da.defined, "h5md")? {
                        Some(q) => Extra::Quantity(q),
                        None => {
                            let known = "position image velocity force species author box rho pressure mu beta strain_rate mass stress c_ID c_ID[i] v_name";
                            let mut e = a
                                .error_at(
                                    i,
                                    format!("invalid keyword '{word}' in dump h5md command"),
                                )
                                .expected(format!("one of {known}"));
                            if let Some(h) =
                                crate::input::suggest::did_you_mean(word, known.split(' '))
                            {
                                e = e.hint(h);
                            }
                            return Err(e);
                        }
                    },
                };
                // `c_ID[i]` is stored as element `c_ID_i`: brackets in HDF5
                // paths confuse h5dump's subsetting syntax.
                let name = word.replace('[', "_").replace(']', "");
                if el.extras.iter().any(|(n, _)| *n == name) {
                    return Err(a.error_at(i, format!("'{word}' is given twice")));
                }
                el.extras.push((name, extra));
            }
        }
        i += 1;
    }
    Ok(el)
}

#[cfg(not(feature = "hdf5"))]
fn create(da: &DumpArgs) -> Result<Box<dyn Dump>> {
    parse(da)?;
    Err(da
        .args
        .error_at(
            2,
            "dump h5md needs HDF5: this talus was built without the hdf5 feature",
        )
        .hint("rebuild with the default features, or use dump custom"))
}

#[cfg(feature = "hdf5")]
fn create(da: &DumpArgs) -> Result<Box<dyn Dump>> {
    writer::create(da, parse(da)?)
}

#[cfg(feature = "hdf5")]
mod writer {
    use super::super::fields::{attribute_values, quantity_values, selected};
    use super::super::registry::{DumpArgs, FILE};
    use super::{Elements, Extra};
    use crate::input::diagnostics::Result;
    use crate::output::h5md::{
        Boundary, ExtraData, ExtraField, Frame, FrameBox, H5mdOptions, H5mdWriter, Units,
    };
    use crate::run::dump::{assemble, yes_no, Columns, DumpSettings, DumpStyle, Styled};
    use crate::run::{ArgError, Dump, Evaluator};
    use crate::system::lattice::Units as UnitStyle;
    use crate::system::System;
    use nalgebra::{Matrix3, Vector3};

    /// The dump.
    pub struct H5mdDump {
        groupbit: u32,
        elements: Elements,
        unwrap: bool,
        si: bool,
        writer: Option<H5mdWriter>,
    }

    /// Unit strings of the standard elements, SI or none (H5MD writes no
    /// unit attribute for an empty string).
    fn units(style: UnitStyle) -> Units {
        match style {
            UnitStyle::Si => Units::default(),
            _ => Units {
                system: String::new(),
                length: String::new(),
                time: String::new(),
                velocity: String::new(),
                force: String::new(),
            },
        }
    }

    /// The author of a dump without `author NAME`: the login name from the
    /// environment (`USER`, else `LOGNAME`), else `unknown`.
    pub(super) fn author_from_environment(var: impl Fn(&str) -> Option<String>) -> String {
        ["USER", "LOGNAME"]
            .iter()
            .find_map(|k| var(k).filter(|v| !v.trim().is_empty()))
            .unwrap_or_else(|| "unknown".to_string())
    }

    pub(super) fn create(da: &DumpArgs, elements: Elements) -> Result<Box<dyn Dump>> {
        let writer = if da.defined.writer() {
            let options = H5mdOptions {
                author: (elements.author.clone())
                    .unwrap_or_else(|| author_from_environment(|k| std::env::var(k).ok())),
                units: units(da.system.units),
                fixed_box: false,
                xdmf: true,
            };
            Some(
                H5mdWriter::create(&da.file, &da.group, options)
                    .map_err(|m| da.args.error_at(FILE, m))?,
            )
        } else {
            None
        };
        let settings = DumpSettings::new(&da.id, &da.file, da.every, true);
        let style = H5mdDump {
            groupbit: da.groupbit,
            elements,
            unwrap: false,
            si: da.system.units == UnitStyle::Si,
            writer,
        };
        Ok(Box::new(Styled { settings, style }))
    }

    /// The three components of column `col` of `frame` as vectors.
    fn vectors(frame: &Columns, col: usize) -> Vec<Vector3<f64>> {
        frame.values[col]
            .chunks_exact(3)
            .map(|c| Vector3::new(c[0], c[1], c[2]))
            .collect()
    }

    impl H5mdDump {
        /// The local columns: type, position, then velocity, force and
        /// image when written, then the extras.
        fn local(&self, ev: &mut dyn Evaluator) -> std::result::Result<Columns, String> {
            let rows = selected(ev.system(), self.groupbit);
            let mut quantities = Vec::new();
            for (_, extra) in &self.elements.extras {
                if let Extra::Quantity(q) = extra {
                    quantities.push(quantity_values(ev, q, &rows)?);
                }
            }
            let sys: &System = ev.system();
            let a = &sys.atoms;
            let mut cols: Vec<(usize, Vec<f64>)> = Vec::new();
            cols.push((1, rows.iter().map(|&i| f64::from(a.kind[i])).collect()));
            let position = rows.iter().flat_map(|&i| {
                let x = match (self.unwrap, sys.domain.as_ref()) {
                    (true, Some(d)) => d.unwrap(&a.x[i], &a.image[i]),
                    _ => a.x[i],
                };
                [x.x, x.y, x.z]
            });
            cols.push((3, position.collect()));
            let vec3 = |v: &[Vector3<f64>]| -> Vec<f64> {
                rows.iter()
                    .flat_map(|&i| [v[i].x, v[i].y, v[i].z])
                    .collect()
            };
            if self.elements.velocity {
                cols.push((3, vec3(&a.v)));
            }
            if self.elements.force {
                cols.push((3, vec3(&a.f)));
            }
            if self.elements.image {
                let image = rows.iter().flat_map(|&i| a.image[i].map(f64::from));
                cols.push((3, image.collect()));
            }
            let mut quantities = quantities.into_iter();
            for (_, extra) in &self.elements.extras {
                cols.push(match extra {
                    Extra::Attribute(name, _) => (1, attribute_values(sys, name, &rows)),
                    Extra::Stress => (
                        9,
                        rows.iter()
                            .flat_map(|&i| {
                                let m = a.stress[i];
                                (0..9).map(move |k| m[(k / 3, k % 3)])
                            })
                            .collect(),
                    ),
                    Extra::Quantity(_) => (1, quantities.next().unwrap_or_default()),
                });
            }
            let mut local = Columns::new(cols.iter().map(|c| c.0).collect());
            local.values = cols.into_iter().map(|c| c.1).collect();
            local.tag = rows.iter().map(|&i| a.tag[i]).collect();
            Ok(local)
        }
    }

    /// The unit of an extra (SI only).
    fn extra_unit(extra: &Extra, si: bool) -> &'static str {
        match (extra, si) {
            (Extra::Attribute(_, unit), true) => unit,
            (Extra::Stress, true) => "Pa",
            _ => "",
        }
    }

    impl DumpStyle for H5mdDump {
        const NAME: &'static str = "h5md";
        const KEYWORDS: &'static [&'static str] = &["unwrap"];

        fn reads_forces(&self) -> bool {
            self.elements.force
        }

        fn modify(&mut self, words: &[&str]) -> std::result::Result<Option<usize>, ArgError> {
            match words[0] {
                "unwrap" => {
                    self.unwrap = yes_no(words, 1)?;
                    Ok(Some(2))
                }
                "sort" if words.get(1) == Some(&"id") => Ok(Some(2)),
                "sort" => Err(ArgError::new(
                    1,
                    "dump h5md always writes its atoms sorted by ID; sort cannot be turned off",
                )),
                _ => Ok(None),
            }
        }

        fn write(
            &mut self,
            _settings: &DumpSettings,
            ev: &mut dyn Evaluator,
        ) -> std::result::Result<(), String> {
            let local = self.local(ev)?;
            let Some(frame) = assemble(local, ev.comm(), true)? else {
                return Ok(());
            };
            let Some(writer) = self.writer.as_mut() else {
                return Ok(());
            };
            let sys = ev.system();
            let Some(domain) = sys.domain.as_ref() else {
                return Err("there is no simulation box".into());
            };
            let (lo, hi) = (domain.lo(), domain.hi());
            let boundary = domain.periodicity().map(|p| {
                if p {
                    Boundary::Periodic
                } else {
                    Boundary::NonPeriodic
                }
            });
            let species: Vec<u32> = frame.values[0].iter().map(|&t| t as u32).collect();
            let position = vectors(&frame, 1);
            let mut col = 2;
            let mut next = |on: bool| {
                on.then(|| {
                    col += 1;
                    col - 1
                })
            };
            let velocity = next(self.elements.velocity).map(|c| vectors(&frame, c));
            let force = next(self.elements.force).map(|c| vectors(&frame, c));
            let image: Option<Vec<[i32; 3]>> = next(self.elements.image).map(|c| {
                frame.values[c]
                    .chunks_exact(3)
                    .map(|v| [v[0] as i32, v[1] as i32, v[2] as i32])
                    .collect()
            });
            let first_extra = col;
            let tensors: Vec<Vec<Matrix3<f64>>> = self
                .elements
                .extras
                .iter()
                .enumerate()
                .map(|(k, (_, e))| match e {
                    Extra::Stress => frame.values[first_extra + k]
                        .chunks_exact(9)
                        .map(Matrix3::from_row_slice)
                        .collect(),
                    _ => Vec::new(),
                })
                .collect();
            let extras: Vec<ExtraField> = self
                .elements
                .extras
                .iter()
                .enumerate()
                .map(|(k, (name, e))| ExtraField {
                    name,
                    unit: extra_unit(e, self.si),
                    data: match e {
                        Extra::Stress => ExtraData::Tensor(&tensors[k]),
                        _ => ExtraData::Scalar(&frame.values[first_extra + k]),
                    },
                })
                .collect();
            let h5frame = Frame {
                step: sys.step as i64,
                time: sys.time,
                dimension: sys.dimension,
                sim_box: FrameBox {
                    lo: lo.into(),
                    edges: (hi - lo).into(),
                    boundary,
                },
                id: &frame.tag,
                species: &species,
                position: &position,
                velocity: velocity.as_deref(),
                force: force.as_deref(),
                image: image.as_deref(),
                extras: &extras,
            };
            writer.append_frame(&h5frame)
        }
    }
}

#[cfg(all(test, feature = "hdf5"))]
mod tests {
    use super::writer::author_from_environment;

    #[test]
    fn the_author_comes_from_user_then_logname() {
        let env = |pairs: &'static [(&'static str, &'static str)]| {
            move |k: &str| {
                (pairs.iter())
                    .find(|(name, _)| *name == k)
                    .map(|(_, v)| v.to_string())
            }
        };
        assert_eq!(
            author_from_environment(env(&[("USER", "ada"), ("LOGNAME", "bob")])),
            "ada"
        );
        assert_eq!(
            author_from_environment(env(&[("USER", " "), ("LOGNAME", "bob")])),
            "bob"
        );
        assert_eq!(author_from_environment(env(&[])), "unknown");
    }
}
