//! Time from `didChange` to `publishDiagnostics` for the shipped examples: the server
//! runs in its own thread on a pair of pipes, as under an editor, and each iteration
//! sends a whole new text and waits for its diagnostics.

#[path = "../tests/lsp/client.rs"]
mod client;

use criterion::{Criterion, criterion_group, criterion_main};

fn did_change_to_diagnostics(c: &mut Criterion) {
    for (name, text) in [
        ("hop", include_str!("../examples/thesis/hop.egraph")),
        (
            "hop_loose_hip_balance",
            include_str!("../examples/thesis/hop_loose_hip_balance.egraph"),
        ),
    ] {
        let mut client = client::Client::start();
        client.open(text);
        // Two texts in turn, so that every change really changes the text.
        let edited = text.replacen("when L0.vz <= 0", "when L0.vz <= 0.0", 1);
        let mut version = 1;
        c.bench_function(&format!("lsp/did_change_to_diagnostics/{name}"), |b| {
            b.iter(|| {
                version += 1;
                let t = if version % 2 == 0 { &edited } else { text };
                client.change(version, t)
            });
        });
        client.shutdown();
    }
}

criterion_group!(benches, did_change_to_diagnostics);
criterion_main!(benches);
