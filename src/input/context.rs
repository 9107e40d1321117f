//! TEMPORARY
use crate::simulation::Simulation;
pub struct SimContext<'a> {
    pub sim: &'a mut Simulation,
}
impl<'a> SimContext<'a> {
    pub fn new(sim: &'a mut Simulation) -> Self {
        Self { sim }
    }
}
impl super::expr::EvalContext for SimContext<'_> {}
