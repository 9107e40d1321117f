//! `read_data` remaps atoms given outside a periodic box into it with their
//! image flags (LAMMPS's rule), so unwrapped positions are kept; outside a
//! non-periodic dimension it is an error naming the atom.

mod common;
use common::script;
use nalgebra::Vector3;
use talus::output::console::{Capture, Console};
use talus::simulation::{Options, Simulation};

const DATA: &str = "LAMMPS data file\n\n3 atoms\n1 atom types\n\n0 4 xlo xhi\n0 4 ylo yhi\n\
                    0 4 zlo zhi\n\nMasses\n\n1 2.0\n\nAtoms # sph\n\n\
                    1 1 1.0 0.0 1.0 4.5 0.5 0.5\n\
                    2 1 1.0 0.0 1.0 -0.5 9.25 0.5 -1 0 0\n\
                    3 1 1.0 0.0 1.0 1.0 1.0 Z\n";

fn read(z: &str, boundary: &str) -> (Simulation, Result<(), String>) {
    let dir = std::env::temp_dir().join(format!("talus-read-data-{}-{z}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("box.data");
    std::fs::write(&file, DATA.replace('Z', z)).unwrap();
    let cap = Capture::default();
    let mut sim = Simulation::new(
        Console::new(Some(Box::new(cap.clone()))),
        Options::default(),
    );
    let text = format!(
        "units si\natom_style sph\nboundary {boundary}\nread_data {}\n",
        file.display()
    );
    let r = script(&mut sim, &text).map_err(|e| e.to_string());
    (sim, r)
}

#[test]
fn periodic_atoms_are_wrapped_with_image_flags() {
    let (sim, r) = read("3.5", "p p f");
    r.unwrap();
    let a = &sim.system.atoms;
    let by_tag = |t: i64| (0..a.nlocal).find(|&i| a.tag[i] == t).unwrap();
    let (i1, i2) = (by_tag(1), by_tag(2));
    // 4.5 in [0, 4): 0.5 with image +1.
    assert_eq!(a.x[i1], Vector3::new(0.5, 0.5, 0.5));
    assert_eq!(a.image[i1], [1, 0, 0]);
    // x -0.5 (image -1) -> 3.5, image -2; y 9.25 -> 1.25, image +2.
    assert_eq!(a.x[i2], Vector3::new(3.5, 1.25, 0.5));
    assert_eq!(a.image[i2], [-2, 2, 0]);
    // The unwrapped positions are those of the file.
    let d = sim.system.domain.as_ref().unwrap();
    assert_eq!(
        d.unwrap(&a.x[i2], &a.image[i2]),
        Vector3::new(-4.5, 9.25, 0.5)
    );
}

#[test]
fn outside_a_fixed_dimension_is_an_error() {
    let (_, r) = read("4.5", "p p f");
    let m = r.unwrap_err();
    assert!(
        m.contains("atom 3 at (1 1 4.5) is outside the box along the non-periodic z"),
        "{m}"
    );
}
