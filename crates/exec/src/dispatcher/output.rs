//! The output of an instant: every active C-node's primitive, summed per port
//! (C-Node.CalcOutput, Algorithm 15; eq. 5.5).

use egc_graph::State;

use super::Dispatcher;

impl Dispatcher<'_> {
    /// C-Node.CalcOutput (Algorithm 15) for every active node; each port sums its
    /// inputs (eq. 5.5).
    pub(super) fn calc_outputs<S: State + ?Sized>(&mut self, state: &S) {
        let g = self.graph;
        for out in &mut self.port_outputs {
            *out = 0.0;
        }
        let mut times = std::mem::take(&mut self.times_buf);
        let mut signals = std::mem::take(&mut self.signals_buf);
        for &c in self.active_nodes.items() {
            self.work += 1;
            let node = &g.controls[c];
            times.clear();
            for (i, &p) in node.points.iter().enumerate() {
                // A point not placed yet (its end hangs on an unpredicted event) is
                // taken one width after the point before it.
                let t = self.time[p].unwrap_or_else(|| match i.checked_sub(1) {
                    Some(j) => times[j] + self.widths[c].get(j).copied().unwrap_or(0.0),
                    None => self.now,
                });
                times.push(t);
            }
            // A servo's state and rate, read now (a bell has none).
            signals.clear();
            for x in &node.primitive.signals {
                signals.push(x.eval(&self.params, state));
            }
            let f = node
                .primitive
                .kind
                .output(self.now, &times, &self.values[c], &signals);
            if let Some(out) = self.port_outputs.get_mut(node.port)
                && f.is_finite()
            {
                *out += f;
            }
        }
        self.times_buf = times;
        self.signals_buf = signals;
    }
}
