//! Any text through the front end: parse, check, render the diagnostics every way `egc
//! check` can, and format. None of it may panic; formatting a file must keep `check`'s
//! verdict and be idempotent.
#![no_main]

use egc::check::check_source;
use egc::diag::{HumanStyle, json_file, render_human, render_json, render_short};
use egc::fmt::format_source;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(source) = std::str::from_utf8(data) else {
        return;
    };
    let checked = check_source(source);
    let style = HumanStyle {
        color: false,
        width: None,
    };
    let _ = render_human(&checked.diagnostics, "fuzz.egraph", source, style);
    let _ = render_short(&checked.diagnostics, "fuzz.egraph", source);
    let _ = render_json(
        vec![json_file(&checked.diagnostics, "fuzz.egraph", source)],
        false,
    );
    if let Ok(formatted) = format_source(source) {
        let again = format_source(&formatted).expect("formatted text parses");
        assert_eq!(again, formatted, "formatting is idempotent");
        let refmt = check_source(&formatted);
        assert_eq!(
            refmt.has_errors(),
            checked.has_errors(),
            "formatting keeps the verdict"
        );
    }
});
