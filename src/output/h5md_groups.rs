//! What an H5MD file holds before it is read: whether it is one, and the
//! names of its particle groups (`/particles/<group>`), for the messages
//! of `talus analyze`.

use std::path::Path;

/// Names of the particle groups of the H5MD file at `path`, sorted; fails
/// if the file is not HDF5 or has no `/h5md` or `/particles` group.
pub fn particle_groups(path: &Path) -> Result<Vec<String>, String> {
    let name = path.display();
    let file = hdf5::File::open(path).map_err(|e| format!("'{name}' is not an HDF5 file ({e})"))?;
    if file.group("h5md").is_err() {
        return Err(format!("'{name}' is HDF5 but not H5MD (no /h5md group)"));
    }
    let particles = file
        .group("particles")
        .map_err(|_| format!("'{name}' has no /particles group"))?;
    let mut names = particles
        .member_names()
        .map_err(|e| format!("'{name}': cannot list /particles ({e})"))?;
    names.sort();
    Ok(names)
}
