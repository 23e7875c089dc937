//! The checker: semantic stages over the AST and lowering to the compiled graph.
//!
//! Each stage takes what the ones before it produced and returns its own result, in the
//! order [`run`] calls them, each in its own module:
//! - [`setting`] ([`setting::Setting`]): the robots and the `world` block ([`world`],
//!   [`robot`], [`mujoco`]); the only stage that reads files (a robot's URDF through
//!   [`Files`]);
//! - [`declare`] ([`declare::Declared`]): every node, point and port name (duplicates,
//!   unknown primitives and joints); [`resolve`]: what a name refers to;
//! - [`lower`] ([`lower::Lowered`]): expressions ([`expr`]), primitive arguments, edges
//!   and the objective, in source order, so that parameters are numbered in source
//!   order; [`structure`]: where an edge may go (Constraints 5 and 6); and the `learn`
//!   block ([`learn`]);
//! - the analyses, which read the stages before them through one [`Analysis`]: whether
//!   the file has one start and one end node, and one port a joint ([`declare`]);
//!   [`slips`]: what checks clean but cannot be meant (a joint started outside its
//!   range, degrees for radians, nothing to maximise); [`metric_sign`]: the sign of every
//!   metric (Constraints 3, 4 and 8), giving [`metric_sign::Signs`]; [`reach`]: what the
//!   start node reaches (Constraints 1 and 2); [`cycles`]: the loops, giving the ones
//!   that check clean; [`timing`]: the order of the point times, and how early each
//!   point can come, and [`order`]: no point before the previous event of its event
//!   (Constraint 7);
//! - [`build`]: the compiled graph, only when there is no error, consuming the lowered
//!   graph and what the analyses gave.
//!
//! The eight constraints are those of thesis appendix B. Every stage pushes its problems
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
mod setting;
pub mod settings;
mod slips;
mod structure;
pub mod suggest;
mod timing;
mod vary;
mod world;

use std::path::{Path, PathBuf};

use ast::{Item, Span};
use egc_diag::{self as diag, Diagnostic};
use egc_graph::{self as graph, EventKind, Expr, PointId, PrimitiveKind, Program};
use egc_syntax::{self as syntax, ast};

pub use cycles::LoopBound;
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
    run(
        file,
        &setting::Reader {
            dir,
            files: &*files,
        },
    )
}

/// The stages in order, each handed what the ones before it produced. The graph-wide
/// analyses need a start node to measure from; the program is built only when no stage
/// found an error. Every stage pushes its problems into one list and goes on.
fn run(file: &ast::File, reader: &setting::Reader) -> Report {
    let mut sink: Vec<Diagnostic> = file.errors.iter().map(|e| e.to_diagnostic()).collect();
    let setting = setting::settle(file, reader, &mut sink);
    let declared = declare::declare(file, &setting, &mut sink);
    let lowered = lower::lower(file, &setting, &declared, &mut sink);
    let learn = learn::lower_learn_blocks(file, &setting, &mut sink);
    let analysis = Analysis::new(&setting, &declared, &lowered);
    declare::check_start_end(&analysis, file, &mut sink);
    declare::check_ports(&analysis, &mut sink);
    slips::check_slips(&analysis, file, &mut sink);
    let timed = declared.start.map(|_| {
        let signs = metric_sign::check_signs(&analysis, &mut sink);
        reach::check_reachability(&analysis, &mut sink);
        let loops = cycles::check_loops(&analysis, &mut sink);
        timing::check_timing(&analysis, &signs, &mut sink);
        (signs, loops)
    });
    let loops = timed
        .as_ref()
        .map_or_else(Vec::new, |(_, l)| cycles::loop_bounds(l));
    diag::sort(&mut sink);
    let ok = !sink.iter().any(Diagnostic::is_error);
    let param_spans = if ok {
        lowered.params.iter().map(|p| p.spans).collect()
    } else {
        Vec::new()
    };
    // Without an error there is a start node: its absence is EG125, or the error of the
    // statement that declares it.
    let program = match timed {
        Some((signs, checked_loops)) if ok => Some(build::build(
            &setting,
            &declared,
            lowered,
            build::Analysed {
                signs,
                loops: checked_loops,
                learn,
            },
        )),
        _ => None,
    };
    Report {
        loops,
        diagnostics: sink,
        program,
        param_spans,
        imports: setting.imports,
        names: setting.names,
    }
}

/// What the analyses read, all of it final: they run after lowering, so none of them
/// sees a graph half-built, and none changes what another one reads.
pub(crate) struct Analysis<'a> {
    pub setting: &'a setting::Setting,
    pub declared: &'a declare::Declared,
    pub lowered: &'a lower::Lowered,
    /// Every parameter's range over its `learn` bounds: the same for every analysis.
    pub bounds: Vec<Interval>,
}

impl<'a> Analysis<'a> {
    fn new(
        setting: &'a setting::Setting,
        declared: &'a declare::Declared,
        lowered: &'a lower::Lowered,
    ) -> Self {
        let bounds = lowered
            .params
            .iter()
            .map(|p| Interval::new(p.lo, p.hi))
            .collect();
        Analysis {
            setting,
            declared,
            lowered,
            bounds,
        }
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

/// An event node as declared; its condition is lowered later ([`lower::Lowered`]).
struct EventInfo {
    name: String,
    name_span: Span,
    decl_span: Span,
    label: Option<String>,
    kind: EventKind,
    point: PointId,
}

/// A control node as declared; its arguments are lowered later ([`lower::ControlArgs`]).
struct ControlInfo {
    name: String,
    name_span: Span,
    decl_span: Span,
    label: Option<String>,
    kind: Option<PrimitiveKind>,
    points: Vec<PointId>,
}

/// A port as declared; whether a control node writes it is known after lowering.
struct PortInfo {
    name: String,
    name_span: Span,
    joint: Option<egc_sim::PartIndex>,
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
    /// A metric failed to lower: timing below it is not analysed (nor below one whose
    /// sign is wrong, [`metric_sign::Signs`]).
    pub broken: bool,
    /// The text `E1->C11.peak`.
    pub name: String,
    /// The lowered hold-off (`after`), and where it is written.
    pub hold_off: Option<Expr>,
    pub after_span: Option<Span>,
    /// A `repeat` edge: it closes a loop and is not its to-point's `incoming`.
    pub is_back: bool,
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
