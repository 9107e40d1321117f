//! Whether the script's variables read forces: atom vectors `fx fy fz`
//! (atom-style formulas, `fx[ID]`) and the group functions `fcm()` and
//! `torque()`, found in the parsed formulas (a variable *named* `fx` reads
//! nothing). The engine then keeps the pairs of frozen atoms
//! (`crate::run::frozen`), whose forces would lack them otherwise.

use super::expr::{self, ExprKind, GroupFn};
use super::variables::{Variable, Variables};
use crate::run::compute::is_force_attribute;

/// Whether `formula` may read forces; a formula that does not parse might
/// (conservative).
pub fn formula_reads_forces(formula: &str) -> bool {
    let Ok(tree) = expr::parse(formula) else {
        return true;
    };
    let mut reads = false;
    tree.walk(&mut |node| {
        reads |= match &node.kind {
            ExprKind::Name(name) | ExprKind::AtomValue { name, .. } => is_force_attribute(name),
            ExprKind::Group(call) => matches!(call.func, GroupFn::Fcm | GroupFn::Torque),
            _ => false,
        }
    });
    reads
}

/// Whether some equal- or atom-style variable of `vars` may read forces.
pub fn variables_read_forces(vars: &Variables) -> bool {
    vars.names().any(|name| match vars.get(name) {
        Some(Variable::Equal(f) | Variable::Atom(f)) => formula_reads_forces(&f.text),
        _ => false,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_force_vectors_and_force_group_functions_only() {
        for f in [
            "fx",
            "2*fy[7]",
            "sqrt(fz*fz)+x",
            "fcm(all,x)",
            "torque(g,z)",
        ] {
            assert!(formula_reads_forces(f), "{f}");
        }
        for f in ["v_fx+1", "x+vx", "xcm(all,x)", "c_fx", "f_fx[2]", "step*dt"] {
            assert!(!formula_reads_forces(f), "{f}");
        }
        assert!(formula_reads_forces("1 +* 2"), "unparsable: conservative");
    }
}
