//! The checker: semantic passes over the AST and lowering to the compiled graph.
//!
//! The passes, in the order [`Checker::run`] calls them, each in its own module:
//! - [`world`]: the `world` and `learn` blocks (settings and their values);
//! - [`declare`]: every node, point and port name (duplicates, unknown primitives and
//!   joints), whether the file has one start and one end node, and one port a joint;
//! - [`resolve`]: what a name in an edge or `maximize at` refers to;
//! - [`lower`]: expressions ([`expr`]), primitive arguments, edges and the objective,
//!   in source order, so that parameters are numbered in source order;
//! - [`structure`]: where an edge may go (Constraints 5 and 6);
//! - [`metric_sign`]: the sign of every metric (Constraints 3, 4 and 8);
//! - [`reach`]: what the start node reaches (Constraints 1 and 2);
//! - [`timing`]: the order of the point times, and how early each point can come;
//!   [`order`]: no point before the previous event of its event (Constraint 7);
//! - [`slips`]: what checks clean but cannot be meant (a joint started outside its
//!   range, degrees for radians, nothing to maximise);
//! - [`build`]: the compiled graph, only when there is no error.
//!
//! The eight constraints are those of thesis appendix B. Every pass pushes its problems
//! into one list and goes on; the list is sorted by position at the end.

mod build;
pub(crate) mod cycles;
mod declare;
pub(crate) mod expr;
pub(crate) mod interval;
mod learn;
mod lower;
mod metric_sign;
mod mujoco;
mod order;
mod reach;
mod resolve;
pub(crate) mod robot;
pub mod settings;
mod slips;
mod structure;
pub mod suggest;
mod timing;
mod vary;
mod world;

use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};

use ast::{Item, Span};
use egc_diag::{self as diag, Diagnostic};
use egc_graph::{
    self as graph, EventKind, Expr, Objective, Point, PointId, PrimitiveKind, Program,
};
use egc_syntax::{self as syntax, ast};

pub use cycles::LoopBound;
use expr::{LearnParam, Lowerer};
use interval::Interval;

/// A checked file.
#[derive(Clone, Debug)]
pub struct Checked {
    pub file: syntax::ast::File,
    /// Sorted by position; errors and warnings.
    pub diagnostics: Vec<diag::Diagnostic>,
    /// Some iff there is no error.
    pub program: Option<graph::Program>,
    /// Per entry of `program.graph.params` (same index): where its `learn INIT in [..]`
    /// is written: the whole `learn ...` expression span and the INIT expression span,
    /// so `learn` can write `best.egraph` with the learned values filled in.
    pub param_spans: Vec<ParamSpans>,
    /// The files the file imports, with their own diagnostics.
    pub imports: Vec<ImportedFile>,
    /// The state names of the robot the file's world runs.
    pub names: egc_sim::names::Names,
    /// What is proven of each loop (`repeat` edge) that checked clean.
    pub loops: Vec<cycles::LoopBound>,
}

impl Checked {
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(Diagnostic::is_error)
    }

    /// Every diagnostic of the file and of its imports: (file name, text, diagnostics),
    /// the file first.
    pub fn reports<'a>(
        &'a self,
        name: &'a str,
        source: &'a str,
    ) -> impl Iterator<Item = (&'a str, &'a str, &'a [Diagnostic])> {
        std::iter::once((name, source, self.diagnostics.as_slice())).chain(
            self.imports
                .iter()
                .map(|i| (i.name.as_str(), i.text.as_str(), i.diagnostics.as_slice())),
        )
    }

    /// The human rendering of [`Checked::reports`].
    pub fn render_human(&self, name: &str, source: &str, style: diag::HumanStyle) -> String {
        self.reports(name, source)
            .filter(|(_, _, d)| !d.is_empty())
            .map(|(n, s, d)| diag::render_human(d, n, s, style))
            .collect()
    }
}

/// Where one `learn` parameter is written.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ParamSpans {
    pub learn: Span,
    pub init: Span,
}

/// A file another file reads (a robot's URDF), with the problems found in it.
#[derive(Clone, Debug)]
pub struct ImportedFile {
    /// Its path as messages show it: the importing file's directory joined with the path
    /// as written.
    pub name: String,
    pub text: String,
    pub diagnostics: Vec<Diagnostic>,
}

/// Where the checker gets the files a file imports (a robot's URDF): the one way it
/// touches the file system. `egc check` and the other commands read the disk
/// ([`Disk`]); the language server keeps the texts it has read, keyed by the file's
/// size and time, so that a keystroke in the `.egraph` file reads no URDF again.
pub trait Files: Send + Sync {
    /// The text of the file at `path` (the importing file's directory joined with the
    /// path as written), or why it is not read, in words for a diagnostic.
    fn read(&self, path: &Path) -> Result<String, String>;
}

/// The files on disk, read by [`robot::read_robot_file`]'s rules: regular files only, of
/// bounded size, in UTF-8.
#[derive(Clone, Copy, Debug, Default)]
pub struct Disk;

impl Files for Disk {
    fn read(&self, path: &Path) -> Result<String, String> {
        robot::read_robot_file(path)
    }
}

/// Parse, check and lower one file; the files it imports are read relative to the
/// current directory.
pub fn check_source(source: &str) -> Checked {
    check_source_at(source, None)
}

/// Parse, check and lower the file at `path` (whose text is `source`): the files it
/// imports are read relative to its directory (the current one for `None`).
pub fn check_source_at(source: &str, path: Option<&Path>) -> Checked {
    let file = syntax::parse(source);
    let report = check_file(&file, path.and_then(Path::parent));
    Checked {
        file,
        diagnostics: report.diagnostics,
        program: report.program,
        param_spans: report.param_spans,
        imports: report.imports,
        names: report.names,
        loops: report.loops,
    }
}

/// `source`, a file in `from`, as a file in `to` says it: every `robot NAME from "PATH";`
/// and `world NAME from "PATH"` rewritten to name the same file from `to` (so that a copy of the file in an
/// experiment's directory still finds its robots).
pub fn rebase_imports(source: &str, from: &Path, to: &Path) -> String {
    let file = syntax::parse(source);
    let mut out = source.to_string();
    let mut paths: Vec<&ast::StrLit> = file
        .items
        .iter()
        .filter_map(|item| match item {
            Item::Robot(ast::RobotDecl {
                body: ast::RobotBody::Import(path),
                ..
            }) => Some(path),
            // A MuJoCo world's model, as a robot's URDF file.
            Item::World(ast::WorldBlock {
                model: Some(path), ..
            }) => Some(path),
            _ => None,
        })
        .collect();
    // From the end, so that earlier spans stay valid.
    paths.sort_by_key(|p| std::cmp::Reverse(p.span.start));
    for p in paths {
        let target = from.join(&p.value);
        let Some(rel) = relative(to, &target) else {
            continue;
        };
        let text = rel
            .to_string_lossy()
            .replace('\\', "\\\\")
            .replace('"', "\\\"");
        out.replace_range(p.span.start..p.span.end, &format!("\"{text}\""));
    }
    out
}

/// `path` without `.` and with each `..` taking away the component before it.
pub(crate) fn lexical(path: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in path.components() {
        match c {
            std::path::Component::CurDir => {}
            std::path::Component::ParentDir
                if out.file_name().is_some() && !out.ends_with("..") =>
            {
                out.pop();
            }
            c => out.push(c.as_os_str()),
        }
    }
    out
}

/// `target` as a path relative to the directory `dir` (both made absolute first).
fn relative(dir: &Path, target: &Path) -> Option<PathBuf> {
    let dir = std::path::absolute(dir).ok()?;
    let target = std::path::absolute(target).ok()?;
    fn normal(p: &Path) -> Vec<std::path::Component<'_>> {
        let mut v = Vec::new();
        for c in p.components() {
            match c {
                std::path::Component::CurDir => {}
                std::path::Component::ParentDir if v.len() > 1 => {
                    v.pop();
                }
                c => v.push(c),
            }
        }
        v
    }
    let (d, t) = (normal(&dir), normal(&target));
    let common = d.iter().zip(&t).take_while(|(a, b)| a == b).count();
    let mut rel = PathBuf::new();
    for _ in common..d.len() {
        rel.push("..");
    }
    for c in &t[common..] {
        rel.push(c.as_os_str());
    }
    Some(rel)
}

/// What checking a parsed file found.
#[derive(Clone, Debug)]
pub struct Report {
    /// Sorted by position.
    pub diagnostics: Vec<Diagnostic>,
    /// Some iff there is no error.
    pub program: Option<Program>,
    /// As [`Checked::param_spans`].
    pub param_spans: Vec<ParamSpans>,
    pub imports: Vec<ImportedFile>,
    /// The state names of the robot the file's world runs.
    pub names: egc_sim::names::Names,
    /// As [`Checked::loops`].
    pub loops: Vec<cycles::LoopBound>,
}

/// Check and lower a parsed file; the files it imports are read relative to `dir` (the
/// current directory for `None`).
pub fn check_file(file: &ast::File, dir: Option<&Path>) -> Report {
    check_file_with(file, dir, std::sync::Arc::new(Disk))
}

/// [`check_file`], with the imports read through `files`.
pub fn check_file_with(
    file: &ast::File,
    dir: Option<&Path>,
    files: std::sync::Arc<dyn Files>,
) -> Report {
    let mut cx = Checker {
        dir: dir.map(Path::to_path_buf),
        files: Some(files),
        ..Checker::default()
    };
    cx.run(file);
    let loops = cx.loop_bounds();
    let mut diagnostics = cx.diagnostics;
    diag::sort(&mut diagnostics);
    let ok = !diagnostics.iter().any(Diagnostic::is_error);
    let spans = cx.params.iter().map(|p| p.spans).collect();
    Report {
        loops,
        diagnostics,
        program: if ok { cx.program } else { None },
        param_spans: if ok { spans } else { Vec::new() },
        imports: cx.imports,
        names: cx.names,
    }
}

/// A node name's meaning.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum NodeRef {
    Event(usize),
    Control(usize),
    /// Declared by a statement that did not parse: the name is known, what it stands
    /// for is not, so nothing that uses it is checked or reported.
    Unknown,
}

struct EventInfo {
    name: String,
    name_span: Span,
    decl_span: Span,
    label: Option<String>,
    kind: EventKind,
    point: PointId,
    condition: Option<Expr>,
}

struct ControlInfo {
    name: String,
    name_span: Span,
    decl_span: Span,
    label: Option<String>,
    port: Option<usize>,
    kind: Option<PrimitiveKind>,
    /// Lowered widths and values; `None` where an argument is missing or wrong.
    widths: Vec<Option<Expr>>,
    values: Vec<Option<Expr>>,
    signals: Vec<Option<Expr>>,
    points: Vec<PointId>,
}

struct PortInfo {
    name: String,
    name_span: Span,
    joint: Option<egc_sim::PartIndex>,
    used: bool,
}

/// An edge whose ends resolved.
pub(crate) struct EdgeInfo {
    pub span: Span,
    pub from: PointId,
    pub to: PointId,
    pub m0: Option<Expr>,
    pub m: Option<Expr>,
    pub by_span: Option<Span>,
    /// The edge has a `predict` clause (which may have failed to lower).
    pub predict_written: bool,
    pub is_ee: bool,
    pub is_lead: bool,
    /// The metric failed to lower or its sign is wrong: timing below it is not analysed.
    pub broken: bool,
    /// The text `E1->C11.peak`.
    pub name: String,
    /// The lowered hold-off (`after`), and where it is written.
    pub hold_off: Option<Expr>,
    pub after_span: Option<Span>,
    /// A `repeat` edge: it closes a loop and is not its to-point's `incoming`.
    pub is_back: bool,
}

#[derive(Default)]
struct Checker {
    diagnostics: Vec<Diagnostic>,
    params: Vec<LearnParam>,
    /// `params`' ranges, as far as computed.
    param_bounds: Vec<Interval>,
    world: egc_sim::World,
    /// The spreads of the world block: the worlds learning scores on.
    variation: egc_sim::Variation,
    /// The state names of the world's robot.
    names: egc_sim::names::Names,
    /// The directory imports are read from (`None`: the current one).
    dir: Option<PathBuf>,
    /// What reads them (`None`: [`Disk`]).
    files: Option<std::sync::Arc<dyn Files>>,
    imports: Vec<ImportedFile>,
    /// The robots the file declares (`None`: one with an error).
    robots: Vec<world::DeclaredRobot>,
    nodes: HashMap<String, (NodeRef, Span)>,
    events: Vec<EventInfo>,
    controls: Vec<ControlInfo>,
    ports: Vec<PortInfo>,
    port_names: HashMap<String, usize>,
    /// Ports declared by statements that did not parse (their joints are unknown).
    unknown_ports: HashSet<String>,
    /// Start and end nodes declared by statements that did not parse.
    unknown_start: bool,
    unknown_end: bool,
    /// A control node was declared by a statement that did not parse (its port is
    /// unknown).
    unknown_control: bool,
    /// To-points of edges left out of the graph because of an error: reachability
    /// counts them as reached, so that one error is not followed by an EG001 for
    /// everything behind it.
    excused: Vec<PointId>,
    /// An edge left out for a to-point that names no node, not even nearly: which node
    /// it was meant to reach is unknown, so every node that no edge reaches is excused.
    unknown_target: bool,
    points: Vec<Point>,
    edges: Vec<EdgeInfo>,
    start: Option<usize>,
    end: Option<usize>,
    objective: Option<Objective>,
    learn: graph::LearnSettings,
    program: Option<Program>,
    /// The `repeat` edges, as lowered ([`cycles`]).
    loops: Vec<cycles::LoopInfo>,
    /// The sampled values `X@E` the expressions read: (signal, event), by slot.
    samples: Vec<(graph::Recorded, usize)>,
    /// The nodes the file's edges lead into, as written (`E1`, and `C1` for `C1.start`).
    edge_targets: HashSet<String>,
    /// `stop when COND;`, lowered, and where the first one is written.
    stop: Option<Expr>,
    stop_span: Option<Span>,
}

impl Checker {
    fn push(&mut self, d: Diagnostic) {
        self.diagnostics.push(d);
    }

    /// The passes in order. The graph-wide constraints need a start node to measure
    /// from; the program is built only when no pass found an error.
    fn run(&mut self, file: &ast::File) {
        for e in &file.errors {
            self.push(e.to_diagnostic());
        }
        let (mut worlds, mut learns) = (Vec::new(), Vec::new());
        for item in &file.items {
            match item {
                Item::World(w) => worlds.push(w),
                Item::Learn(l) => learns.push(l),
                Item::Robot(r) => self.declare_robot(r),
                _ => {}
            }
        }
        (self.world, self.names, self.variation) =
            match worlds.first().and_then(|w| Some((*w, w.model.as_ref()?))) {
                Some((block, path)) => {
                    world::duplicate_worlds(&worlds, &mut self.diagnostics);
                    let (world, names) = self.mujoco_world(block, path);
                    (world, names, egc_sim::Variation::default())
                }
                None => world::lower_world(&worlds, &self.robots, &mut self.diagnostics),
            };
        self.declare(file);
        self.lower_items(file);
        self.excuse_broken_edges(file);
        {
            // Learning settings are constants: they never make parameters.
            let mut unused = Vec::new();
            let mut lw = Lowerer::new(
                &mut self.diagnostics,
                &mut unused,
                self.world.gravity,
                &self.names,
            );
            self.learn = learn::lower_learn(&learns, &mut lw);
        }
        self.check_start_end(file);
        self.check_ports();
        self.check_slips(file);
        if self.start.is_some() {
            self.check_signs();
            self.check_reachability();
            self.check_loops();
            self.check_timing();
        }
        if !self.diagnostics.iter().any(Diagnostic::is_error) {
            self.program = Some(self.build());
        }
    }

    /// A `robot` statement: lowered now, as the world block selects one by its name.
    fn declare_robot(&mut self, r: &ast::RobotDecl) {
        if let Some(first) = self.robots.iter().find(|d| d.name.name == r.name.name) {
            let first = first.name.span;
            self.duplicate(&r.name, first, "robot");
            return;
        }
        let robot = match &r.body {
            ast::RobotBody::Block(entries) => {
                let mut unused = Vec::new();
                let mut lw = Lowerer::new(
                    &mut self.diagnostics,
                    &mut unused,
                    self.world.gravity,
                    &self.names,
                );
                robot::lower_block(&r.name, entries, &mut lw).map(|robot| (robot, [0.0; 3]))
            }
            ast::RobotBody::Import(path) => self.import_robot(&r.name, path),
        };
        let (robot, base_position) = match robot {
            Some((robot, at)) => (Some(robot), at),
            None => (None, [0.0; 3]),
        };
        self.robots.push(world::DeclaredRobot {
            name: r.name.clone(),
            robot,
            base_position,
        });
    }

    /// Every parameter's range, over its `learn` bounds.
    fn param_ranges(&self) -> Vec<Interval> {
        self.params
            .iter()
            .map(|p| Interval::new(p.lo, p.hi))
            .collect()
    }
}

/// A number for messages: short, without noise digits.
pub(crate) fn fmt_num(x: f64) -> String {
    if x.is_infinite() {
        return if x > 0.0 {
            "+inf".into()
        } else {
            "-inf".into()
        };
    }
    if x.abs() >= 1e9 {
        // Past here the rounding below would print every digit (or overflow).
        return egc_sim::compact(x);
    }
    let r = (x * 1e6).round() / 1e6;
    format!("{r}")
}

#[cfg(test)]
mod tests;
