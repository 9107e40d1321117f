//! `fix ID GROUP halt N ATTRIBUTE OPERATOR VALUE [error hard|soft|continue]
//! [message yes|no]`: every N steps compares an attribute with a value and
//! stops the run when the condition holds (LAMMPS `fix halt`).
//!
//! - ATTRIBUTE: `v_name` (an equal-style or internal variable, evaluated
//!   with everything it refers to) or `tlimit` (wall-clock seconds since the
//!   step loop of this run started, the maximum over ranks);
//! - OPERATOR: `<` `<=` `>` `>=` `==` `!=` `|^` (exclusive or: exactly one
//!   of attribute and value is non-zero);
//! - `error hard` (default): the run fails with the message; `soft`: the run
//!   ends cleanly after this step and later `run` commands take no steps;
//!   `continue`: the run ends cleanly, later runs go on;
//! - `message yes` (default) prints `Fix halt condition for fix-id ID met on
//!   step N with value V` when a soft or continue halt triggers.
//!
//! The group is ignored, as in LAMMPS. The check happens on steps that are
//! multiples of N, after every fix's end-of-step work and before the thermo
//! output of that step (which is then always printed).

use super::registry::{FixArgs, FixStyleEntry, FIRST};
use crate::input::diagnostics::Result;
use crate::run::monitor::{Evaluator, Quantity, Stop};
use crate::run::thermo::format_shortest;
use crate::run::{Fix, Hooks};

/// The registry entry.
pub const ENTRY: FixStyleEntry = FixStyleEntry {
    name: "halt",
    usage: "fix ID GROUP halt N v_name|tlimit OPERATOR VALUE [error hard|soft|continue] [message yes|no]",
    summary: "stop the run when a variable (or the elapsed time) meets a condition",
    create,
};

/// The comparison operators, as typed.
pub const OPERATORS: [&str; 7] = ["<", "<=", ">", ">=", "==", "!=", "|^"];

/// What is compared.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Attribute {
    /// `v_name`.
    Variable(String),
    /// `tlimit`.
    Tlimit,
}

/// How a met condition ends the run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OnHalt {
    /// The run fails with an error.
    Hard,
    /// The run ends; later runs take no steps.
    Soft,
    /// The run ends; later runs go on.
    Continue,
}

/// Whether `attribute OPERATOR value` holds (`op` indexes [`OPERATORS`]).
pub fn condition(op: usize, attribute: f64, value: f64) -> bool {
    match op {
        0 => attribute < value,
        1 => attribute <= value,
        2 => attribute > value,
        3 => attribute >= value,
        4 => attribute == value,
        5 => attribute != value,
        _ => (attribute == 0.0) != (value == 0.0),
    }
}

fn create(fa: &FixArgs) -> Result<Box<dyn Fix>> {
    let a = fa.args;
    a.count(FIRST + 4, usize::MAX)?;
    let every = a.count_arg(FIRST, "N (steps between checks)")?;
    if every == 0 {
        return Err(a
            .error_at(FIRST, "fix halt needs N >= 1")
            .expected("the number of steps between checks, at least 1"));
    }
    let word = a.str(FIRST + 1, "the attribute: v_name or tlimit")?;
    let attribute = match word {
        "tlimit" => Attribute::Tlimit,
        "bondmax" | "diskfree" => {
            return Err(a
                .error_at(
                    FIRST + 1,
                    format!("fix halt attribute '{word}' is not supported by talus"),
                )
                .expected("v_name or tlimit")
                .hint(if word == "bondmax" {
                    "talus has no bonds"
                } else {
                    "check free space outside talus, e.g. with a variable set by the job script"
                }))
        }
        w if w.starts_with("v_") => {
            let name = &w[2..];
            match fa.defined.variable(name) {
                None => {
                    return Err(a
                        .error_at(
                            FIRST + 1,
                            format!("fix halt variable '{name}' is not defined"),
                        )
                        .hint("define it with 'variable NAME equal FORMULA' before the fix"))
                }
                Some("equal" | "internal") => Attribute::Variable(name.to_string()),
                Some(style) => {
                    return Err(a
                        .error_at(
                            FIRST + 1,
                            format!("fix halt variable '{name}' is {style}-style, not equal-style"),
                        )
                        .expected("an equal-style variable"))
                }
            }
        }
        _ => {
            return Err(a
                .error_at(FIRST + 1, format!("invalid fix halt attribute '{word}'"))
                .expected("v_name (an equal-style variable) or tlimit")
                .hint("a thermo keyword goes through a variable: variable n equal atoms"))
        }
    };
    let op = a.choice(FIRST + 2, "fix halt operator", &OPERATORS)?;
    let value = a.f64(FIRST + 3, "the value compared with")?;
    let mut on_halt = OnHalt::Hard;
    let mut message = true;
    let mut i = FIRST + 4;
    while i < a.len() {
        match a.choice(i, "fix halt keyword", &["error", "message"])? {
            0 => {
                on_halt = match a.choice(i + 1, "error setting", &["hard", "soft", "continue"])? {
                    0 => OnHalt::Hard,
                    1 => OnHalt::Soft,
                    _ => OnHalt::Continue,
                }
            }
            _ => message = a.yes_no(i + 1, "yes or no")?,
        }
        i += 2;
    }
    Ok(Box::new(Halt {
        id: fa.id.clone(),
        groupbit: fa.groupbit,
        every,
        attribute,
        op,
        value,
        on_halt,
        message,
    }))
}

/// The fix.
#[derive(Clone, Debug)]
pub struct Halt {
    id: String,
    groupbit: u32,
    every: u64,
    attribute: Attribute,
    op: usize,
    value: f64,
    on_halt: OnHalt,
    message: bool,
}

impl Halt {
    /// A halt checking `attribute OPERATORS[op] value` every `every` steps.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        id: &str,
        every: u64,
        attribute: Attribute,
        op: usize,
        value: f64,
        on_halt: OnHalt,
        message: bool,
    ) -> Self {
        Halt {
            id: id.to_string(),
            groupbit: 1,
            every: every.max(1),
            attribute,
            op: op.min(OPERATORS.len() - 1),
            value,
            on_halt,
            message,
        }
    }
}

impl Fix for Halt {
    fn id(&self) -> &str {
        &self.id
    }

    fn style(&self) -> &'static str {
        "halt"
    }

    fn groupbit(&self) -> u32 {
        self.groupbit
    }

    fn hooks(&self) -> Hooks {
        Hooks::NONE
    }

    /// Reads no forces itself (the variables it reads are checked as
    /// such).
    fn forces_read(&self) -> u32 {
        0
    }

    fn evaluates(&self) -> bool {
        true
    }

    fn evaluate(
        &mut self,
        ev: &mut dyn Evaluator,
        setup: bool,
    ) -> std::result::Result<Option<Stop>, String> {
        let step = ev.system().step;
        if setup || !step.is_multiple_of(self.every) {
            return Ok(None);
        }
        let value = match &self.attribute {
            Attribute::Variable(name) => ev.scalar(&Quantity::variable(name))?,
            Attribute::Tlimit => {
                let t = ev.run_seconds();
                ev.comm().allreduce_max(t)
            }
        };
        if !condition(self.op, value, self.value) {
            return Ok(None);
        }
        let text = format!(
            "Fix halt condition for fix-id {} met on step {step} with value {}",
            self.id,
            format_shortest(value)
        );
        match self.on_halt {
            OnHalt::Hard => Err(text),
            soft => {
                if self.message {
                    ev.print(&text);
                }
                Ok(Some(Stop {
                    reason: text,
                    soft: soft == OnHalt::Soft,
                }))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn operators_follow_lammps() {
        assert!(condition(0, 1.0, 2.0) && !condition(0, 2.0, 2.0));
        assert!(condition(1, 2.0, 2.0) && !condition(1, 2.5, 2.0));
        assert!(condition(2, 3.0, 2.0) && !condition(2, 2.0, 2.0));
        assert!(condition(3, 2.0, 2.0) && !condition(3, 1.0, 2.0));
        assert!(condition(4, 2.0, 2.0) && !condition(4, 2.0, 2.5));
        assert!(condition(5, 2.0, 2.5) && !condition(5, 2.0, 2.0));
        // |^: exactly one of the two is non-zero.
        assert!(condition(6, 0.0, 1.0) && condition(6, 3.0, 0.0));
        assert!(!condition(6, 0.0, 0.0) && !condition(6, 2.0, 1.0));
    }
}
