//! Typed problems: each kind of problem is a struct declared once, with its code, its
//! severity, and how its message, labels and help are made from its fields. A caller
//! builds the struct and converts it (`Diagnostic::from`, `.into()`), so the same
//! sentence is never written at two places, and a kind cannot name a code the table
//! ([`crate::codes`]) lacks: the code is one of its constants.
//!
//! A code may have several kinds (EG140, "a robot property has a bad value", is said of
//! a shape, a mass, a joint type, ...): the codes are what a reader looks up, the kinds
//! are the sentences.

use crate::Severity;

/// A kind of problem, as [`problems!`] declares it: its name, code and severity, so that
/// the declarations can be checked against the codes table.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Kind {
    pub name: &'static str,
    pub code: &'static str,
    pub severity: Severity,
}

/// Declares kinds of problems, and `KINDS`, the list of them. Each kind reads:
///
/// ```text
/// /// Doc comment.
/// struct Name { field: Type, ... }
///     = error(CODE)                      // or warning(CODE)
///     message("format string", args...)  // fields are in scope by name
///     label(span_expr, "format string", args...)
///     secondary(span_expr, "format string", args...)   // any number of them
///     more(expr)                         // optional: Vec<Label> of extra secondaries
///     help("format string", args...)     // optional, or:
///     help_opt(expr)                     // optional: an Option<String>
///     ;
/// ```
///
/// The fields are public, so a caller builds the struct by name.
#[macro_export]
macro_rules! problems {
    ($(
        $(#[$meta:meta])*
        struct $name:ident { $($(#[$fmeta:meta])* $field:ident : $fty:ty),* $(,)? }
        = $sev:ident ( $code:ident )
        message ( $($msg:tt)+ )
        label ( $span:expr, $($label:tt)+ )
        $( secondary ( $sspan:expr, $($slabel:tt)+ ) )*
        $( more ( $more:expr ) )?
        $( help ( $($help:tt)+ ) )?
        $( help_opt ( $help_opt:expr ) )?
        ;
    )*) => {
        $(
            $(#[$meta])*
            #[derive(Clone, Debug, PartialEq)]
            pub struct $name { $($(#[$fmeta])* pub $field: $fty),* }

            impl $name {
                pub const CODE: &'static str = $crate::codes::$code;
                pub const SEVERITY: $crate::Severity = $crate::problems!(@severity $sev);
            }

            impl From<$name> for $crate::Diagnostic {
                #[allow(unused_variables, unused_mut, clippy::useless_format)]
                fn from(problem: $name) -> $crate::Diagnostic {
                    let $name { $($field),* } = problem;
                    let message = format!($($msg)+);
                    let primary = $crate::Label::new($span, format!($($label)+));
                    let mut secondary: Vec<$crate::Label> = vec![
                        $($crate::Label::new($sspan, format!($($slabel)+)),)*
                    ];
                    $(secondary.extend($more);)?
                    let help: Option<String> = None;
                    $(let help = Some(format!($($help)+));)?
                    $(let help: Option<String> = $help_opt;)?
                    $crate::Diagnostic {
                        code: $name::CODE,
                        severity: $name::SEVERITY,
                        message,
                        help,
                        primary,
                        secondary,
                    }
                }
            }
        )*

        /// Every kind of problem declared here.
        pub const KINDS: &[$crate::problem::Kind] = &[$(
            $crate::problem::Kind {
                name: stringify!($name),
                code: $name::CODE,
                severity: $name::SEVERITY,
            },
        )*];
    };
    (@severity error) => { $crate::Severity::Error };
    (@severity warning) => { $crate::Severity::Warning };
}

/// What a problem found at run time has of its own, as [`run_problems!`] declares it:
/// its code and severity, and its sentence. The executor stamps it with the instant and
/// the point or edge it concerns.
pub trait RunProblem {
    const CODE: &'static str;
    const SEVERITY: Severity;
    fn message(&self) -> String;
}

/// Declares kinds of problems that only a run shows, and `KINDS`, the list of them, as
/// [`problems!`] does for the checker's (a run has no source span to label):
///
/// ```text
/// /// Doc comment.
/// struct Name { field: Type, ... }
///     = warning(CODE)                    // or error(CODE)
///     message("format string", args...)  // fields are in scope by name
///     ;
/// ```
#[macro_export]
macro_rules! run_problems {
    ($(
        $(#[$meta:meta])*
        struct $name:ident { $($(#[$fmeta:meta])* $field:ident : $fty:ty),* $(,)? }
        = $sev:ident ( $code:ident )
        message ( $($msg:tt)+ )
        ;
    )*) => {
        $(
            $(#[$meta])*
            #[derive(Clone, Debug, PartialEq)]
            pub struct $name { $($(#[$fmeta])* pub $field: $fty),* }

            impl $crate::problem::RunProblem for $name {
                const CODE: &'static str = $crate::codes::$code;
                const SEVERITY: $crate::Severity = $crate::problems!(@severity $sev);
                #[allow(unused_variables, clippy::useless_format)]
                fn message(&self) -> String {
                    let $name { $($field),* } = self;
                    format!($($msg)+)
                }
            }
        )*

        /// Every kind of problem declared here.
        pub const KINDS: &[$crate::problem::Kind] = &[$(
            $crate::problem::Kind {
                name: stringify!($name),
                code: <$name as $crate::problem::RunProblem>::CODE,
                severity: <$name as $crate::problem::RunProblem>::SEVERITY,
            },
        )*];
    };
}
