//! `rosa check`: the separation checker's verdict on a schedule file.

use rosa_core::checker::Violation;

/// `rosa check` output.
/// `rosa check --json`: the checker's verdict on a schedule file.
#[derive(Debug, Clone, serde::Serialize)]
pub struct CheckReport {
    pub instance: String,
    pub passed: bool,
    /// Each violation, as the text table writes it.
    pub violations: Vec<String>,
}

impl CheckReport {
    pub fn new(instance: &str, violations: &[Violation]) -> CheckReport {
        CheckReport {
            instance: instance.to_owned(),
            passed: violations.is_empty(),
            violations: violations.iter().map(ToString::to_string).collect(),
        }
    }
}

pub fn violations_text(violations: &[Violation]) -> String {
    if violations.is_empty() {
        return "schedule passes the separation checker: no violations\n".into();
    }
    let mut out = format!("{} violation(s):\n", violations.len());
    for v in violations {
        out += &format!("  {v}\n");
    }
    out
}
