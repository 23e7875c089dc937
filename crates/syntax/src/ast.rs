//! The abstract syntax tree of an `.egraph` file. Every node carries its byte span.

// Spans belong to the diagnostics layer (labels point at them); the tree re-exports
// them, as every node carries one.
pub use super::error::{
    DeclKind, Declared, Limit, Salvaged, SyntaxError, SyntaxErrorKind, Unclosed,
};
pub use egc_diag::Span;

/// A name as written.
#[derive(Clone, Debug, PartialEq)]
pub struct Ident {
    pub name: String,
    pub span: Span,
}

/// A string literal (labels), without the quotes, escapes resolved.
#[derive(Clone, Debug, PartialEq)]
pub struct StrLit {
    pub value: String,
    pub span: Span,
}

/// A parsed file: the statements that parsed, and the ones that did not.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct File {
    pub items: Vec<Item>,
    /// One per broken statement (recovery skips to the next `;` or `}`).
    pub errors: Vec<SyntaxError>,
    /// Every comment, in source order (the formatter keeps them).
    pub comments: Vec<Comment>,
}

/// A `// ...` or `/* ... */` comment; `text` includes the delimiters.
#[derive(Clone, Debug, PartialEq)]
pub struct Comment {
    pub text: String,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Item {
    World(WorldBlock),
    Robot(RobotDecl),
    Port(PortDecl),
    Start(StartDecl),
    Event(EventDecl),
    End(EventDecl),
    Control(ControlDecl),
    Edge(EdgeDecl),
    Maximize(MaximizeDecl),
    Learn(LearnBlock),
    Stop(StopDecl),
}

impl Item {
    pub fn span(&self) -> Span {
        match self {
            Item::World(x) => x.span,
            Item::Robot(x) => x.span,
            Item::Port(x) => x.span,
            Item::Start(x) => x.span,
            Item::Event(x) | Item::End(x) => x.span,
            Item::Control(x) => x.span,
            Item::Edge(x) => x.span,
            Item::Maximize(x) => x.span,
            Item::Stop(x) => x.span,
            Item::Learn(x) => x.span,
        }
    }
}

/// `world NAME { KEY = VALUE; ... }`
#[derive(Clone, Debug, PartialEq)]
pub struct WorldBlock {
    pub name: Ident,
    /// `from "PATH"`: the MJCF model MuJoCo runs the world on.
    pub model: Option<StrLit>,
    pub entries: Vec<WorldEntry>,
    pub span: Span,
}

/// `J1.range = [lo, hi];`, `dt = 0.001;`, `trampoline = off;`
#[derive(Clone, Debug, PartialEq)]
pub struct WorldEntry {
    /// Dotted key: `["J1", "range"]`, `["dt"]`.
    pub key: Vec<Ident>,
    pub value: WorldValue,
    /// `+/- AMOUNT[%]`: the value varies from world to world.
    pub spread: Option<Spread>,
    pub span: Span,
}

/// `+/- AMOUNT` or `+/- AMOUNT%` after a world setting.
#[derive(Clone, Debug, PartialEq)]
pub struct Spread {
    pub amount: Expr,
    /// Written with `%`: a share of the value, not an amount in its unit.
    pub percent: bool,
    pub span: Span,
}

impl WorldEntry {
    /// The key as written, `J1.range`.
    pub fn key_text(&self) -> String {
        self.key
            .iter()
            .map(|i| i.name.as_str())
            .collect::<Vec<_>>()
            .join(".")
    }
    pub fn key_span(&self) -> Span {
        self.key[0].span.to(self.key[self.key.len() - 1].span)
    }
}

#[derive(Clone, Debug, PartialEq)]
pub enum WorldValue {
    Expr(Expr),
    /// `[lo, hi]`
    Range(Expr, Expr, Span),
    /// `off`
    Off(Span),
    /// No `= VALUE`, only a spread (`trampoline.stiffness +/- 20%;`): the world's own
    /// value varies. The span is the key's.
    Unset(Span),
}

/// `robot NAME from "PATH";` or `robot NAME { ENTRY ... }`
#[derive(Clone, Debug, PartialEq)]
pub struct RobotDecl {
    pub name: Ident,
    pub body: RobotBody,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum RobotBody {
    /// `from "PATH.urdf"`: the path as written, relative to the file.
    Import(StrLit),
    /// `{ ... }`
    Block(Vec<RobotEntry>),
}

/// One entry of a robot block.
#[derive(Clone, Debug, PartialEq)]
pub enum RobotEntry {
    /// `base = fixed;`
    Setting(WorldEntry),
    /// `link NAME ["role"] (PROPERTY, ...);`
    Link(LinkEntry),
    /// `joint NAME ["role"]: PARENT -> CHILD (PROPERTY, ...);`
    Joint(JointEntry),
}

impl RobotEntry {
    pub fn span(&self) -> Span {
        match self {
            RobotEntry::Setting(e) => e.span,
            RobotEntry::Link(e) => e.span,
            RobotEntry::Joint(e) => e.span,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct LinkEntry {
    pub name: Ident,
    pub label: Option<StrLit>,
    pub properties: Vec<Property>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct JointEntry {
    pub name: Ident,
    pub label: Option<StrLit>,
    pub parent: Ident,
    pub child: Ident,
    pub properties: Vec<Property>,
    pub span: Span,
}

/// `mass: 2.1`, `axis: [0, 1, 0]`, `shape: cylinder(0.05, 0.7) at [0, 0, -0.35]`
#[derive(Clone, Debug, PartialEq)]
pub struct Property {
    pub name: Ident,
    pub value: PropertyValue,
    /// `at [x, y, z]`
    pub at: Option<Vector>,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub enum PropertyValue {
    Expr(Expr),
    Vector(Vector),
}

impl PropertyValue {
    pub fn span(&self) -> Span {
        match self {
            PropertyValue::Expr(e) => e.span,
            PropertyValue::Vector(v) => v.span,
        }
    }
}

/// `[e, e, ...]`
#[derive(Clone, Debug, PartialEq)]
pub struct Vector {
    pub items: Vec<Expr>,
    pub span: Span,
}

/// `port NAME -> JOINT;`
#[derive(Clone, Debug, PartialEq)]
pub struct PortDecl {
    pub name: Ident,
    pub joint: Ident,
    pub span: Span,
}

/// `start NAME;`
#[derive(Clone, Debug, PartialEq)]
pub struct StartDecl {
    pub name: Ident,
    pub span: Span,
}

/// `event NAME ["label"] when COND;` and `end NAME ["label"] when COND;`
#[derive(Clone, Debug, PartialEq)]
pub struct EventDecl {
    pub name: Ident,
    pub label: Option<StrLit>,
    pub condition: Expr,
    pub span: Span,
}

/// `control NAME ["label"] on PORT = PRIMITIVE(ARG: EXPR, ...);`
#[derive(Clone, Debug, PartialEq)]
pub struct ControlDecl {
    pub name: Ident,
    pub label: Option<StrLit>,
    pub port: Ident,
    pub primitive: Ident,
    pub args: Vec<Arg>,
    pub span: Span,
}

/// `ARG: EXPR`
#[derive(Clone, Debug, PartialEq)]
pub struct Arg {
    pub name: Ident,
    pub value: Expr,
    pub span: Span,
}

/// `E1` or `C11.peak`.
#[derive(Clone, Debug, PartialEq)]
pub struct PointRef {
    pub node: Ident,
    pub point: Option<Ident>,
    pub span: Span,
}

/// `[repeat] FROM -> TO [by EXPR] [predict EXPR] [after EXPR] [until EXIT or ...];`
#[derive(Clone, Debug, PartialEq)]
pub struct EdgeDecl {
    pub from: PointRef,
    pub to: PointRef,
    pub by: Option<Expr>,
    pub predict: Option<Expr>,
    /// A hold-off [s]: the to-event is watched for only from this long after the
    /// reference occurred (event edges only).
    pub after: Option<Box<Expr>>,
    /// `repeat`: the edge closes a loop back to an earlier event.
    pub repeat: Option<Box<Repeat>>,
    pub span: Span,
}

/// The `repeat` of an edge that closes a loop, with its `until` clause.
#[derive(Clone, Debug, PartialEq)]
pub struct Repeat {
    /// The word `repeat`.
    pub span: Span,
    /// The `until ...` clause, if written.
    pub until: Option<Until>,
}

/// `until EXIT or EXIT ...`
#[derive(Clone, Debug, PartialEq)]
pub struct Until {
    pub exits: Vec<LoopExit>,
    pub span: Span,
}

/// How a loop may end.
#[derive(Clone, Debug, PartialEq)]
pub enum LoopExit {
    /// `until E9`: no lap begins once the event has occurred.
    Event(Ident),
    /// `until 20 laps`: at most this many laps (the number as written).
    Laps { count: f64, span: Span },
    /// `until duration`: laps go on to the end of the run.
    Duration(Span),
}

impl LoopExit {
    pub fn span(&self) -> Span {
        match self {
            LoopExit::Event(name) => name.span,
            LoopExit::Laps { span, .. } | LoopExit::Duration(span) => *span,
        }
    }
}

/// `maximize [at EVENT]: EXPR;`
#[derive(Clone, Debug, PartialEq)]
pub struct MaximizeDecl {
    pub at: Option<Ident>,
    /// `maximize at stop:`: read when the run ends (where the word `stop` is).
    pub at_stop: Option<Span>,
    pub expr: Expr,
    pub span: Span,
}

/// `stop when COND;`
#[derive(Clone, Debug, PartialEq)]
pub struct StopDecl {
    pub condition: Expr,
    pub span: Span,
}

/// `learn { KEY = VALUE; ... }`
#[derive(Clone, Debug, PartialEq)]
pub struct LearnBlock {
    pub entries: Vec<LearnEntry>,
    pub span: Span,
}

/// `population = 20;`, `optimizer = cmaes;` (an identifier value is a `Name` expr).
#[derive(Clone, Debug, PartialEq)]
pub struct LearnEntry {
    pub key: Ident,
    pub value: Expr,
    pub span: Span,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    pub kind: ExprKind,
    pub span: Span,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UnaryOp {
    Neg,
    Not,
}

pub use egc_ops::BinaryOp;

#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    /// `0.1`, `5e-3`.
    Number(f64),
    /// `true`, `false`.
    Bool(bool),
    /// A name, possibly dotted: `pi`, `g`, `t`, `height`, `L0.vz`, `J1.q`, `cmaes`.
    Name(Vec<Ident>),
    Unary(UnaryOp, Box<Expr>),
    Binary(BinaryOp, Box<Expr>, Box<Expr>),
    /// `sqrt(x)`, `contact(L3)`, `contact()`.
    Call(Ident, Vec<Expr>),
    /// `learn INIT in [LO, HI]`.
    Learn {
        init: Box<Expr>,
        lo: Box<Expr>,
        hi: Box<Expr>,
    },
    /// `(e)`, kept so spans and the formatter see the parentheses.
    Paren(Box<Expr>),
    /// `com.vx@E2`: the state name's value when the event last occurred.
    Sampled {
        state: Vec<Ident>,
        event: Ident,
    },
}
