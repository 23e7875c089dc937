//! The generator of valid files (`egc_syntax::testgen`, for benchmarks and tests) makes
//! valid files: here, the first layer that can check them.

use egc_check::check_source;
use egc_syntax::testgen::graph;

#[test]
fn generated_graphs_are_valid() {
    for n in [0, 1, 9, 10, 11, 57] {
        let c = check_source(&graph(n));
        assert!(c.diagnostics.is_empty(), "{n}: {:?}", c.diagnostics);
        let p = c.program.expect("a program");
        assert_eq!(p.graph.controls.len(), n);
        // Three learnable arguments per node plus one per node's edge, plus the
        // learnable delays between events.
        assert_eq!(p.graph.params.len(), 4 * n + n / 10);
    }
}
