//! Named groups of atoms as bits of the per-atom mask (LAMMPS allows 32
//! groups; group `all` is bit 0 and always exists).

/// Most groups that can exist at once, `all` included.
pub const MAX_GROUPS: usize = 32;

/// Group names by bit.
#[derive(Debug, Clone)]
pub struct Groups {
    names: Vec<Option<String>>,
}

impl Default for Groups {
    fn default() -> Self {
        let mut names = vec![None; MAX_GROUPS];
        names[0] = Some("all".to_string());
        Self { names }
    }
}

impl Groups {
    /// The bit index of group `name`.
    pub fn find(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n.as_deref() == Some(name))
    }

    /// The mask bit of group `name`.
    pub fn bit(&self, name: &str) -> Option<u32> {
        self.find(name).map(|i| 1u32 << i)
    }

    /// The bit index of `name`, creating the group if needed; `None` when
    /// all 32 are taken.
    pub fn find_or_create(&mut self, name: &str) -> Option<usize> {
        if let Some(i) = self.find(name) {
            return Some(i);
        }
        let free = self.names.iter().position(Option::is_none)?;
        self.names[free] = Some(name.to_string());
        Some(free)
    }

    /// Forgets group `name` (not `all`); returns its bit index.
    pub fn delete(&mut self, name: &str) -> Option<usize> {
        let i = self.find(name).filter(|&i| i != 0)?;
        self.names[i] = None;
        Some(i)
    }

    /// The name of each bit (`None` for a free one), for restart files.
    pub fn by_bit(&self) -> &[Option<String>] {
        &self.names
    }

    /// Groups with the names of [`Groups::by_bit`]; bit 0 must be `all`.
    pub fn from_bits(names: Vec<Option<String>>) -> Result<Self, String> {
        if names.len() != MAX_GROUPS || names[0].as_deref() != Some("all") {
            return Err(format!(
                "expected {MAX_GROUPS} group slots starting with 'all'"
            ));
        }
        Ok(Self { names })
    }

    /// Names of all existing groups, by bit.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.names.iter().filter_map(|n| n.as_deref())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn create_find_delete() {
        let mut g = Groups::default();
        assert_eq!(g.bit("all"), Some(1));
        assert_eq!(g.find_or_create("wall"), Some(1));
        assert_eq!(g.bit("wall"), Some(2));
        assert_eq!(g.delete("all"), None);
        assert_eq!(g.delete("wall"), Some(1));
        assert!(g.find("wall").is_none());
        for k in 0..31 {
            assert!(g.find_or_create(&format!("g{k}")).is_some());
        }
        assert_eq!(g.find_or_create("one_too_many"), None);
    }
}
