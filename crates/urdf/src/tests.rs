//! One test for each element the reader takes in, and for each warning and error: a
//! small URDF, and the robot fields or the diagnostic it must give. The helpers that
//! write and read the small files are here; the tests are in `parts`, `warnings`,
//! `errors` and `files`.

use nalgebra::{Matrix3, Vector3};

use egc_diag::Diagnostic;

use super::{Defaults, Imported, read};

mod errors;
mod files;
mod parts;
mod warnings;

const DEFAULTS: Defaults = Defaults {
    limit_stiffness: 500.0,
    limit_damping: 5.0,
    armature: 0.01,
};

/// A `<link>` with a unit mass and inertia and whatever `body` adds.
fn link(name: &str, body: &str) -> String {
    format!(
        r#"<link name="{name}">
  <inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial>
  {body}
</link>
"#
    )
}

/// A joint of `kind` from `parent` to `child` with whatever `body` adds.
fn joint(name: &str, kind: &str, parent: &str, child: &str, body: &str) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}">
  <parent link="{parent}"/><child link="{child}"/>
  {body}
</joint>
"#
    )
}

const LIMIT: &str = r#"<limit lower="-1" upper="2" effort="10" velocity="3"/>"#;

fn robot(parts: &[String]) -> String {
    format!("<robot name=\"bot\">\n{}</robot>\n", parts.concat())
}

fn ok(text: &str) -> Imported {
    match read(text, &DEFAULTS) {
        Ok(imported) => {
            assert!(!imported.warnings.iter().any(Diagnostic::is_error));
            imported
        }
        Err(errors) => panic!("{text}\ngave errors: {errors:#?}"),
    }
}

/// The errors of a file that must not read.
fn errors(text: &str) -> Vec<Diagnostic> {
    match read(text, &DEFAULTS) {
        Ok(imported) => panic!("{text}\nread as {:#?}", imported.robot),
        Err(errors) => {
            // An error's kind is an error's, a warning's (in `ok`) a warning's.
            assert!(errors.iter().all(Diagnostic::is_error), "{errors:#?}");
            errors
        }
    }
}

/// The one error of a file, and the text its span covers.
fn error(text: &str) -> (Diagnostic, &str) {
    let errors = errors(text);
    assert_eq!(errors.len(), 1, "{errors:#?}");
    let e = errors.into_iter().next().unwrap_or_else(|| unreachable!());
    let at = &text[e.primary.span.range()];
    (e, at)
}

/// The file's one error, held to its message and to the text its label covers.
fn says(text: &str, message: &str, at: &str) -> Diagnostic {
    let (e, covered) = error(text);
    assert_eq!(e.message, message);
    assert_eq!(covered, at);
    e
}

/// The file's errors, held to their messages and the texts their labels cover, in
/// order.
fn found(text: &str, expected: &[(&str, &str)]) {
    held(text, &errors(text), expected);
}

/// The file's warnings (it must read), held as [`found`] holds errors.
fn warned(text: &str, expected: &[(&str, &str)]) {
    held(text, &ok(text).warnings, expected);
}

fn held(text: &str, diagnostics: &[Diagnostic], expected: &[(&str, &str)]) {
    let found: Vec<_> = diagnostics
        .iter()
        .map(|d| (d.message.as_str(), &text[d.primary.span.range()]))
        .collect();
    assert_eq!(found, expected);
}

/// The warnings whose message contains `part`, with the text their spans cover.
fn warnings<'t>(text: &'t str, imported: &Imported, part: &str) -> Vec<(String, &'t str)> {
    imported
        .warnings
        .iter()
        .filter(|w| w.message.contains(part))
        .map(|w| (w.message.clone(), &text[w.primary.span.range()]))
        .collect()
}

fn close(a: &Matrix3<f64>, b: &Matrix3<f64>) -> bool {
    (a - b).amax() < 1e-12
}

fn close_v(a: &Vector3<f64>, b: &Vector3<f64>) -> bool {
    (a - b).amax() < 1e-12
}
