//! The parser: pest (`grammar/eventgraph.pest`) statement by statement, with
//! per-statement recovery and human error messages; `build` turns each statement's
//! pairs into the AST.

use pest::Parser as _;
use pest::error::{ErrorVariant, InputLocation};

use super::ast::{
    DeclKind, Declared, Expr, File, Ident, Item, LearnBlock, Limit, PointRef, RobotBody, RobotDecl,
    Salvaged, Span, SyntaxError, SyntaxErrorKind, Unclosed, WorldBlock,
};
use super::build::{
    build_expr, build_item, build_learn_entry, build_point, build_robot_entry, build_world_entry,
    ident, world_model,
};
use super::{keywords, scan};

#[derive(pest_derive::Parser)]
#[grammar = "../../grammar/eventgraph.pest"]
struct EventGraphParser;

/// Deepest bracket nesting accepted in one statement. Every later pass walks
/// expressions recursively; this bound (with [`MAX_OPERATORS`]) keeps them far from
/// the stack's end on any input.
pub const MAX_DEPTH: usize = 64;
/// Most operator characters accepted in one statement (the eq. 5.7 objective has 40).
pub const MAX_OPERATORS: usize = 1000;

/// Parse a whole file. Never panics; every broken statement becomes one
/// `SyntaxError` in `File::errors`, and parsing resumes at the next statement.
pub fn parse(source: &str) -> File {
    parse_on(source, threads())
}

/// [`parse`] on up to `threads` threads.
fn parse_on(source: &str, threads: usize) -> File {
    let scanned = scan::scan(source);
    let mut file = File {
        comments: scanned.comments,
        ..File::default()
    };
    // A byte-order mark some editors write is not part of the text.
    let mut pos = if source.starts_with('\u{feff}') { 3 } else { 0 };
    // The whole file is split into statements before any is parsed (`split`); should a
    // parsed statement ever end before its extent, the rest is read one statement at a
    // time, each split where the one before it ended.
    let mut limit = usize::MAX;
    loop {
        let (pieces, next) = split(source, pos, scanned.unterminated_comment, &file, limit);
        let statements: Vec<(usize, scan::Extent)> = pieces
            .iter()
            .filter_map(|p| match p {
                Piece::Statement(pos, extent) => Some((*pos, *extent)),
                Piece::Block(_) | Piece::Error(_) => None,
            })
            .collect();
        let mut outcomes =
            parse_statements(source, &statements, &file.comments, threads).into_iter();
        let mut resume = next;
        for piece in pieces {
            match piece {
                Piece::Block(block) => {
                    let Block { item, errors, .. } = *block;
                    file.items.push(item);
                    file.errors.extend(errors);
                }
                Piece::Error(error) => file.errors.push(error),
                Piece::Statement(start, extent) => match outcomes.next() {
                    Some(Ok((item, end))) => {
                        file.items.push(item);
                        if end != extent.end.min(source.len()) {
                            resume = Some(advance(source, start, end));
                            limit = 1;
                            break;
                        }
                    }
                    Some(Err(error)) => file.errors.push(error),
                    None => {}
                },
            }
        }
        match resume {
            Some(at) => pos = at,
            None => break,
        }
    }
    file
}

/// One statement of a file, in the order of the text: a block (parsed while splitting:
/// its end is only known once its entries are), an unterminated comment, or a statement
/// to parse, where it starts and its extent.
enum Piece {
    Block(Box<Block>),
    Error(SyntaxError),
    Statement(usize, scan::Extent),
}

/// Up to `limit` statements from `pos`, as the recovery scan finds them, and where the
/// next one would start (`None` at the end of the file); blocks are parsed on the way.
///
/// A statement is taken to end where its extent does, parsed or not: a parsed one ends
/// with its `;` (or is a block), and the extent ends at the first `;` outside braces (a
/// statement that parses has no braces), so where each statement starts is known before
/// any is parsed, and they can be parsed in any order.
fn split(
    source: &str,
    mut pos: usize,
    unterminated: Option<usize>,
    file: &File,
    limit: usize,
) -> (Vec<Piece>, Option<usize>) {
    let mut pieces = Vec::new();
    while pieces.len() < limit {
        let before = pos;
        pos = scan::skip_trivia(source, pos);
        if let Some(open) = unterminated.filter(|&o| before <= o && o < pos) {
            pieces.push(Piece::Error(unterminated_comment(source, open, open)));
            return (pieces, None);
        }
        if pos >= source.len() {
            return (pieces, None);
        }
        let extent = scan::statement_extent(source, pos);
        if let Some(block) = parse_block(source, pos, &extent, &file.comments) {
            let stop = block
                .errors
                .iter()
                .any(|e| e.kind == SyntaxErrorKind::Unterminated(Unclosed::BlockComment));
            let end = block.end;
            pieces.push(Piece::Block(Box::new(block)));
            if stop {
                return (pieces, None);
            }
            pos = advance(source, pos, end);
            continue;
        }
        pieces.push(Piece::Statement(pos, extent));
        // An unterminated comment runs to the end of the file (and breaks the statement).
        if extent.unterminated_comment.is_some() {
            return (pieces, None);
        }
        pos = advance(source, pos, extent.end);
    }
    (pieces, Some(pos))
}

/// Below this many statements a file is parsed on the calling thread alone: a thread
/// costs more than it saves.
const PARALLEL_MIN: usize = 2_000;

/// The threads a long file is parsed on: one per core, up to 8.
fn threads() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get().min(8))
}

/// Each statement, as `parse_statement` reads it (with what a broken one salvages), in
/// order, with where each parsed one ends. A long file is parsed on every core: pest's time is most of a check's, and
/// statements are parsed independently of each other.
fn parse_statements(
    source: &str,
    statements: &[(usize, scan::Extent)],
    comments: &[super::ast::Comment],
    threads: usize,
) -> Vec<Result<(Item, usize), SyntaxError>> {
    let one = |&(pos, ref extent): &(usize, scan::Extent)| {
        parse_statement(source, pos, extent, comments).map_err(|mut error| {
            error.salvaged = salvage(source, pos, extent.end);
            error
        })
    };
    if threads <= 1 || statements.len() < PARALLEL_MIN {
        return statements.iter().map(one).collect();
    }
    let chunk = statements.len().div_ceil(threads);
    std::thread::scope(|scope| {
        let one = &one;
        // The same stack as a main thread's: pest recurses into brackets (up to
        // `MAX_DEPTH` of them).
        let spawned: Vec<_> = statements
            .chunks(chunk)
            .skip(1)
            .map(|part| {
                let work = move || part.iter().map(one).collect::<Vec<_>>();
                std::thread::Builder::new()
                    .stack_size(8 << 20)
                    .spawn_scoped(scope, work)
                    .map_err(|_| part)
            })
            .collect();
        let mut out: Vec<_> = statements[..chunk].iter().map(one).collect();
        for handle in spawned {
            match handle {
                Ok(handle) => match handle.join() {
                    Ok(part) => out.extend(part),
                    Err(panic) => std::panic::resume_unwind(panic),
                },
                // No thread to be had: this one parses that part too.
                Err(part) => out.extend(part.iter().map(one)),
            }
        }
        out
    })
}

/// What the start of the broken statement at `start` (ending at `end`) still says: the
/// name it declares, or the to-point of an edge.
fn salvage(source: &str, start: usize, end: usize) -> Option<Box<Salvaged>> {
    let salvaged = declared(source, start, end)
        .map(Salvaged::Declares)
        .or_else(|| edge_to(&source[..end.min(source.len())], start).map(Salvaged::EdgeTo))?;
    Some(Box::new(salvaged))
}

/// The to-point of an edge statement at `start` that breaks after `FROM -> TO`.
fn edge_to(source: &str, start: usize) -> Option<PointRef> {
    let point_at = |at: usize| {
        let pair = EventGraphParser::parse(Rule::point, &source[at..])
            .ok()?
            .next()?;
        let end = at + pair.as_span().end();
        Some((build_point(pair, at), end))
    };
    let (_, from_end) = point_at(start)?;
    let arrow = scan::skip_trivia(source, from_end);
    let rest = source[arrow..].strip_prefix("->")?;
    let to = scan::skip_trivia(source, source.len() - rest.len());
    point_at(to).map(|(p, _)| p)
}

/// The declaration a broken statement at `start` (ending at `end`) begins, from its
/// first two words: a declaring keyword and a name (`event E1 "landing" when ...`).
fn declared(source: &str, start: usize, end: usize) -> Option<Declared> {
    let bytes = &source.as_bytes()[..end.min(source.len())];
    let word_end = |from: usize| {
        bytes[from..]
            .iter()
            .position(|&b| !(b.is_ascii_alphanumeric() || b == b'_'))
            .map_or(bytes.len(), |n| from + n)
    };
    let kw_end = word_end(start);
    let kind = match &source[start..kw_end] {
        "port" => DeclKind::Port,
        "start" => DeclKind::Start,
        "event" => DeclKind::Event,
        "end" => DeclKind::End,
        "control" => DeclKind::Control,
        _ => return None,
    };
    let at = scan::skip_trivia(source, kw_end);
    if at == kw_end || at >= bytes.len() || !(bytes[at].is_ascii_alphabetic() || bytes[at] == b'_')
    {
        return None;
    }
    let name_end = word_end(at);
    // A name runs up to a character that cannot be part of one (`E1é` is no name).
    let next_is_letter = source[name_end..]
        .chars()
        .next()
        .is_some_and(char::is_alphanumeric);
    if next_is_letter || keywords::is_keyword(&source[at..name_end]) {
        return None;
    }
    Some(Declared {
        kind,
        name: Ident {
            name: source[at..name_end].to_string(),
            span: Span::new(at, name_end),
        },
    })
}

/// `end` if it lies past `pos`, else the next char boundary: progress, always on a
/// boundary, whatever a recovery scan said.
fn advance(source: &str, pos: usize, end: usize) -> usize {
    if end > pos {
        end.min(source.len())
    } else {
        pos + source[pos..].chars().next().map_or(1, char::len_utf8)
    }
}

/// Parse one expression on its own (the whole input must be the expression).
pub fn parse_expr(source: &str) -> Result<Expr, SyntaxError> {
    let start = scan::skip_trivia(source, 0);
    let whole = Span::new(start, source.len());
    // The limits of a statement hold for a lone expression too (checked up to where
    // it would have to fail anyway: a `;` or a line starting a statement).
    let extent = scan::statement_extent(source, start);
    if let Some(limit) = broken_limit(&extent) {
        return Err(too_deep(limit, start, whole));
    }
    let pairs = EventGraphParser::parse(Rule::expr_here, source)
        .map_err(|e| syntax_error(source, 0, whole, &[], e))?;
    let expr = pairs
        .into_iter()
        .next()
        .and_then(|p| p.into_inner().find(|p| p.as_rule() == Rule::expr))
        .ok_or_else(|| internal(whole))?;
    build_expr(expr, 0)
}

fn unterminated_comment(source: &str, statement_start: usize, open: usize) -> SyntaxError {
    SyntaxError::new(
        SyntaxErrorKind::Unterminated(Unclosed::BlockComment),
        "unterminated block comment: `/*` without a closing `*/`",
        Span::new(open, open + 2),
        Span::new(statement_start, source.len()),
    )
}

fn unterminated_string(open: usize, statement: Span) -> SyntaxError {
    SyntaxError::new(
        SyntaxErrorKind::Unterminated(Unclosed::String),
        "unterminated string: `\"` without a closing `\"` on its line",
        Span::new(open, open + 1),
        statement,
    )
}

/// A parse that failed where the grammar says it cannot: reported, not panicked on.
pub(super) fn internal(span: Span) -> SyntaxError {
    SyntaxError::new(
        SyntaxErrorKind::Internal,
        "this statement could not be read",
        span,
        span,
    )
}

/// The first limit the statement the recovery scan measured breaks, if any. Every
/// later pass walks expressions recursively, and the grammar itself recurses into
/// brackets and `learn`: these bounds keep all of them far from the stack's end on
/// any input.
fn broken_limit(extent: &scan::Extent) -> Option<Limit> {
    if extent.max_depth > MAX_DEPTH {
        Some(Limit::Brackets)
    } else if extent.max_learn_depth > MAX_DEPTH {
        Some(Limit::Learn)
    } else if extent.operators > MAX_OPERATORS {
        Some(Limit::Operators)
    } else {
        None
    }
}

/// The error for a statement, starting at `start`, that breaks `limit`.
fn too_deep(limit: Limit, start: usize, statement: Span) -> SyntaxError {
    SyntaxError::new(
        SyntaxErrorKind::TooDeep(limit),
        too_deep_message(limit),
        Span::new(start, start),
        statement,
    )
}

fn too_deep_message(limit: Limit) -> String {
    match limit {
        Limit::Brackets => format!("brackets nested more than {MAX_DEPTH} deep"),
        Limit::Learn => format!("`learn` nested more than {MAX_DEPTH} deep"),
        Limit::Operators => format!("statement too long: more than {MAX_OPERATORS} operators"),
        Limit::Engine => "statement nested too deeply".to_string(),
    }
}

/// A block parsed entry by entry: the block with its good entries, and one error per
/// broken entry.
struct Block {
    item: Item,
    errors: Vec<SyntaxError>,
    end: usize,
}

/// `world NAME { ... }` or `learn { ... }` at `start`, entry by entry. `None` when no
/// block header is there (or the statement breaks a limit): the caller then reports
/// the statement as a whole.
/// The statements parsed entry by entry.
#[derive(Clone, Copy)]
enum BlockKind {
    World,
    Learn,
    Robot,
}

impl BlockKind {
    fn head(self) -> Rule {
        match self {
            BlockKind::World => Rule::world_head_here,
            BlockKind::Learn => Rule::learn_head_here,
            BlockKind::Robot => Rule::robot_head_here,
        }
    }
    fn entry(self) -> Rule {
        match self {
            BlockKind::World => Rule::world_entry_here,
            BlockKind::Learn => Rule::learn_entry_here,
            BlockKind::Robot => Rule::robot_entry_here,
        }
    }
}

fn parse_block(
    source: &str,
    start: usize,
    extent: &scan::Extent,
    comments: &[super::ast::Comment],
) -> Option<Block> {
    // The limits hold for each entry, which pest parses and every later pass walks on its
    // own (below), not for the block: a robot of 500 links is a long block of short
    // entries, not one long statement.
    //
    // pest sees the statement only, as the recovery scan found it: a `;` outside
    // brackets ends every statement, and an error is then found in time linear in
    // the statement, not in the rest of the file.
    let rest = &source[start..extent.end];
    let kind = if rest.starts_with("world") {
        BlockKind::World
    } else if rest.starts_with("learn") {
        BlockKind::Learn
    } else if rest.starts_with("robot") {
        BlockKind::Robot
    } else {
        return None;
    };
    let head = EventGraphParser::parse(kind.head(), rest).ok()?;
    let head = head.into_iter().next()?;
    let name = head
        .clone()
        .into_inner()
        .find(|p| p.as_rule() == Rule::name)
        .map(|p| ident(&p, start));
    let model = head
        .clone()
        .into_inner()
        .find(|p| p.as_rule() == Rule::world_model)
        .map(|p| world_model(p, start))
        .transpose()
        .ok()?;
    let mut pos = start + head.as_span().end();
    let mut errors = Vec::new();
    let mut world_entries = Vec::new();
    let mut learn_entries = Vec::new();
    let mut robot_entries = Vec::new();
    let end = loop {
        let before = pos;
        pos = scan::skip_trivia(source, pos);
        if let Some(open) = scan::scan(&source[before..pos]).unterminated_comment {
            errors.push(unterminated_comment(source, before + open, before + open));
            break source.len();
        }
        if source.as_bytes().get(pos) == Some(&b'}') {
            break pos + 1;
        }
        if pos >= source.len() || scan::starts_statement(source, pos) {
            // The block was never closed: end it after its last entry.
            let close = trim_end(source, start, pos, comments);
            let found = token_at(source, pos)
                .map_or_else(|| "the end of the file".to_string(), |t| format!("`{t}`"));
            // Nothing is skipped: the block is kept, so the error covers no statement
            // of its own (and never overlaps a broken entry's).
            errors.push(SyntaxError::new(
                SyntaxErrorKind::Expected,
                format!("expected a key or `}}`, found {found}"),
                Span::new(close, close),
                Span::new(close, close),
            ));
            break close;
        }
        let entry = scan::entry_extent(source, pos);
        let statement = Span::new(pos, trim_end(source, pos, entry.end, comments));
        if let Some(limit) = broken_limit(&entry) {
            errors.push(too_deep(limit, pos, statement));
            pos = advance(source, pos, entry.end);
            continue;
        }
        let rule = kind.entry();
        let parsed = EventGraphParser::parse(rule, &source[pos..entry.end])
            .ok()
            .and_then(|pairs| pairs.into_iter().next())
            .and_then(|p| p.into_inner().next());
        if let (Some(open), true) = (entry.unterminated_comment, parsed.is_none()) {
            errors.push(unterminated_comment(source, pos, open));
            break source.len();
        }
        let built = match parsed {
            Some(pair) => {
                let end = pos + pair.as_span().end();
                let result = match kind {
                    BlockKind::World => build_world_entry(pair, pos).map(|e| world_entries.push(e)),
                    BlockKind::Learn => build_learn_entry(pair, pos).map(|e| learn_entries.push(e)),
                    BlockKind::Robot => build_robot_entry(pair, pos).map(|e| robot_entries.push(e)),
                };
                result.map(|()| end).map_err(|mut e| {
                    e.statement = statement;
                    (e, end)
                })
            }
            None => Err((
                entry_error(source, pos, statement, &entry, comments, rule),
                entry.end,
            )),
        };
        let end = match built {
            Ok(end) => end,
            Err((e, end)) => {
                errors.push(e);
                end
            }
        };
        pos = advance(source, pos, end);
    };
    let span = Span::new(start, end);
    let item = match (kind, name) {
        (BlockKind::World, Some(name)) => Item::World(WorldBlock {
            name,
            model,
            entries: world_entries,
            span,
        }),
        (BlockKind::Robot, Some(name)) => Item::Robot(RobotDecl {
            name,
            body: RobotBody::Block(robot_entries),
            span,
        }),
        (BlockKind::World | BlockKind::Robot, None) => return None,
        (BlockKind::Learn, _) => Item::Learn(LearnBlock {
            entries: learn_entries,
            span,
        }),
    };
    Some(Block { item, errors, end })
}

/// The error for a block entry that did not parse.
fn entry_error(
    source: &str,
    pos: usize,
    statement: Span,
    entry: &scan::Extent,
    comments: &[super::ast::Comment],
    rule: Rule,
) -> SyntaxError {
    if let Some(open) = entry.unterminated_string {
        return unterminated_string(open, statement);
    }
    match EventGraphParser::parse(rule, &source[pos..entry.end]) {
        Err(e) => {
            let mut error = syntax_error(source, pos, statement, comments, e);
            // Nothing of the entry could be read: say what may stand there.
            if error.span.start == pos {
                let found = token_at(source, pos).unwrap_or_default();
                error.message = format!("expected a key or `}}`, found `{found}`");
            }
            error
        }
        Ok(_) => internal(statement),
    }
}

/// The statement starting at `start` (already past any whitespace and comments): the
/// item and the position just after it, or the error that covers it.
fn parse_statement(
    source: &str,
    start: usize,
    extent: &scan::Extent,
    comments: &[super::ast::Comment],
) -> Result<(Item, usize), SyntaxError> {
    let statement = Span::new(start, trim_end(source, start, extent.end, comments));
    if let Some(open) = extent.unterminated_comment {
        return Err(unterminated_comment(source, start, open));
    }
    if let Some(limit) = broken_limit(extent) {
        return Err(too_deep(limit, start, statement));
    }
    let rest = &source[start..extent.end];
    let result = EventGraphParser::parse(Rule::statement_here, rest);
    let pairs = match result {
        Ok(pairs) => pairs,
        Err(e) => {
            if let Some(open) = extent.unterminated_string {
                return Err(unterminated_string(open, statement));
            }
            return Err(syntax_error(source, start, statement, comments, e));
        }
    };
    let item = pairs
        .into_iter()
        .next()
        .and_then(|p| p.into_inner().find(|p| p.as_rule() == Rule::statement))
        .and_then(|p| p.into_inner().next())
        .ok_or_else(|| internal(statement))?;
    let end = start + item.as_span().end();
    let item_span = Span::new(start + item.as_span().start(), end);
    build_item(item, start).map(|i| (i, end)).map_err(|mut e| {
        e.statement = item_span;
        e
    })
}

/// End of the statement's text, without trailing whitespace and comments.
fn trim_end(source: &str, start: usize, end: usize, comments: &[super::ast::Comment]) -> usize {
    scan::back_over_trivia(source, comments, end).0.max(start)
}

// ---- error messages ---------------------------------------------------------------

/// What a rule stands for in a message (lower-case, the user's tokens in backticks, as rustc writes them).
fn describe(rule: Rule) -> &'static str {
    match rule {
        Rule::semi => "`;`",
        Rule::comma => "`,`",
        Rule::colon => "`:`",
        Rule::assign => "`=`",
        Rule::arrow => "`->`",
        Rule::lparen => "`(`",
        Rule::rparen => "`)`",
        Rule::lbrack => "`[`",
        Rule::rbrack => "`]`",
        Rule::lbrace => "`{`",
        Rule::rbrace => "`}`",
        Rule::kw_world => "`world`",
        Rule::kw_robot => "`robot`",
        Rule::kw_from => "`from`",
        Rule::ctx_link => "`link`",
        Rule::ctx_joint => "`joint`",
        Rule::kw_port => "`port`",
        Rule::kw_start => "`start`",
        Rule::kw_event => "`event`",
        Rule::kw_end => "`end`",
        Rule::kw_control => "`control`",
        Rule::kw_on => "`on`",
        Rule::kw_maximize => "`maximize`",
        Rule::kw_at => "`at`",
        Rule::kw_learn => "`learn`",
        Rule::kw_in => "`in`",
        Rule::kw_by | Rule::by_clause => "`by`",
        Rule::kw_predict | Rule::predict_clause => "`predict`",
        Rule::kw_when => "`when`",
        Rule::ctx_repeat => "`repeat`",
        Rule::ctx_stop | Rule::at_stop => "`stop`",
        Rule::edge_clauses => "`by`, `predict` or `after`",
        Rule::ctx_after | Rule::after_clause => "`after`",
        Rule::ctx_until | Rule::until_clause => "`until`",
        Rule::ctx_or => "`or`",
        Rule::ctx_laps => "`laps`",
        Rule::until_duration => "`duration`",
        Rule::loop_exit | Rule::lap_count => "an event, `N laps` or `duration`",
        Rule::name | Rule::member | Rule::dotted | Rule::call => "a name",
        Rule::sampled => "a sampled value (`com.vx@E2`)",
        Rule::key | Rule::world_entry | Rule::learn_entry => "a key",
        Rule::point | Rule::node_name => "an event or a control point",
        Rule::arg_name => "an argument name",
        Rule::arg => "an argument (`name: value`)",
        Rule::label | Rule::string_inner => "a label string",
        Rule::range => "a range `[lo, hi]`",
        Rule::vector => "a vector `[x, y, z]`",
        Rule::property => "a property (`name: value`)",
        Rule::properties => "`(`",
        Rule::off => "`off`",
        Rule::spread | Rule::plus_minus => "`+/-`",
        Rule::percent => "`%`",
        Rule::word => "a value",
        Rule::expr
        | Rule::expr_here
        | Rule::paren
        | Rule::learn_expr
        | Rule::number
        | Rule::boolean
        | Rule::neg
        | Rule::not => "an expression",
        Rule::or
        | Rule::and
        | Rule::eq
        | Rule::ne
        | Rule::le
        | Rule::ge
        | Rule::lt
        | Rule::gt
        | Rule::add
        | Rule::sub
        | Rule::mul
        | Rule::div
        | Rule::pow => "an operator",
        Rule::statement
        | Rule::statement_here
        | Rule::file
        | Rule::world_block
        | Rule::port_decl
        | Rule::start_decl
        | Rule::event_decl
        | Rule::end_decl
        | Rule::control_decl
        | Rule::edge_decl
        | Rule::maximize_decl
        | Rule::stop_decl
        | Rule::learn_block
        | Rule::world_head_here
        | Rule::learn_head_here
        | Rule::robot_head_here
        | Rule::robot_import
        | Rule::world_import
        | Rule::robot_block => "a statement",
        Rule::world_model => "`from`",
        Rule::world_entry_here | Rule::learn_entry_here => "a key",
        Rule::robot_entry_here | Rule::robot_entry => "`link`, `joint` or a key",
        Rule::link_entry => "a link",
        Rule::joint_entry => "a joint",
        Rule::EOI => "the end of the file",
        // Silent rules never appear in errors; named for completeness.
        Rule::WHITESPACE | Rule::COMMENT | Rule::line_comment | Rule::block_comment => "a comment",
        Rule::world_value => "a value",
        Rule::learn_value => "a value",
        Rule::prefix | Rule::primary => "an expression",
        Rule::infix => "an operator",
        Rule::ident_char | Rule::ident | Rule::keyword => "a name",
    }
}

/// Where a message lists what it expected: the most specific things first.
fn rank(what: &str) -> u8 {
    match what {
        "a statement" => 0,
        "an expression" => 1,
        "a name" => 2,
        "an operator" => 9,
        s if s.starts_with('`') => 8,
        _ => 3,
    }
}

/// "a", "a or b", "a, b or c".
fn one_of(items: &[&str]) -> String {
    match items {
        [] => String::new(),
        [one] => (*one).to_string(),
        [init @ .., last] => format!("{} or {last}", init.join(", ")),
    }
}

/// The word (or single character) at `pos`, for "found ..." and keyword hints.
fn token_at(source: &str, pos: usize) -> Option<&str> {
    let rest = source.get(pos..)?;
    let first = rest.chars().next()?;
    let len = if first.is_alphanumeric() || first == '_' {
        rest.find(|c: char| !(c.is_alphanumeric() || c == '_'))
            .unwrap_or(rest.len())
    } else {
        first.len_utf8()
    };
    Some(&rest[..len])
}

/// The first escape the grammar does not know in the string opening at `at`, if a
/// string opens there: the position of its `\\` and the character after it.
fn unknown_escape(source: &str, at: usize) -> Option<(usize, char)> {
    let mut chars = source.get(at..)?.strip_prefix('"')?.char_indices();
    while let Some((i, c)) = chars.next() {
        match c {
            '"' | '\n' | '\r' => return None,
            '\\' => match chars.next() {
                Some((_, '"' | '\\' | 'n' | 't')) => {}
                Some((_, other)) => return Some((at + 1 + i, other)),
                None => return None,
            },
            _ => {}
        }
    }
    None
}

/// Turn a pest error for the statement at `base` into a human `SyntaxError`.
fn syntax_error(
    source: &str,
    base: usize,
    statement: Span,
    comments: &[super::ast::Comment],
    error: pest::error::Error<Rule>,
) -> SyntaxError {
    let at = match error.location {
        InputLocation::Pos(p) => base + p,
        InputLocation::Span((s, _)) => base + s,
    };
    let at = at.min(source.len());
    let next_statement = scan::skip_trivia(source, statement.end);
    if at > next_statement {
        // The parse ran on into the statement on the next line (which the recovery
        // scan saw begin there): this one lacks its end.
        let found = token_at(source, next_statement).unwrap_or_default();
        return SyntaxError::new(
            SyntaxErrorKind::Expected,
            format!("expected `;`, found `{found}`"),
            Span::new(statement.end, statement.end),
            statement,
        );
    }
    let (kind, message) = match &error.variant {
        ErrorVariant::ParsingError { positives, .. } => {
            let mut wanted: Vec<&str> = positives.iter().map(|&r| describe(r)).collect();
            wanted.sort_by_key(|w| (rank(w), *w));
            wanted.dedup();
            // Whatever can begin an expression is already said by "an expression".
            if wanted.contains(&"an expression") {
                wanted.retain(|w| !matches!(*w, "a name" | "`(`" | "`learn`" | "a value"));
            }
            // An edge's optional `after` (and a loop's `until`) are named only when
            // nothing else would do: after a metric, `;` and `predict` are what people
            // write next, and the message stays short.
            if wanted.len() > 1 {
                wanted.retain(|w| !matches!(*w, "`after`" | "`until`"));
            }
            // "a statement" says it all when the statement could not even begin.
            if wanted.first() == Some(&"a statement") {
                wanted.truncate(1);
            }
            let mut message = if wanted.is_empty() {
                "unexpected input".to_string()
            } else {
                format!("expected {}", one_of(&wanted))
            };
            match token_at(source, at) {
                Some(tok)
                    if keywords::is_keyword(tok)
                        && wanted.iter().any(|w| {
                            matches!(
                                *w,
                                "a name" | "an argument name" | "an event or a control point"
                            )
                        }) =>
                {
                    message.push_str(&format!(", found keyword `{tok}`"));
                }
                Some(tok) if !tok.trim().is_empty() => {
                    message.push_str(&format!(", found `{tok}`"));
                }
                _ if at >= source.len() => message.push_str(", found the end of the file"),
                _ => {}
            }
            let rest = &source[at..];
            if let Some((pos, escaped)) = unknown_escape(source, at) {
                // The grammar rejects the whole string; the escape it lacks is the cause.
                let message = format!(
                    "unknown escape `\\{escaped}` in a string: the escapes are `\\\"`, `\\\\`, `\\n` and `\\t`"
                );
                let span = Span::new(pos, pos + 1 + escaped.len_utf8());
                return SyntaxError::new(SyntaxErrorKind::Expected, message, span, statement);
            } else if rest
                .chars()
                .next()
                .is_some_and(|c| !c.is_ascii() && c.is_alphanumeric())
            {
                message.push_str(": names are ASCII (letters, digits and `_`)");
            }
            (SyntaxErrorKind::Expected, message)
        }
        // pest's own resource limits ("call limit reached", "stack limit reached").
        ErrorVariant::CustomError { .. } => (
            SyntaxErrorKind::TooDeep(Limit::Engine),
            too_deep_message(Limit::Engine),
        ),
    };
    // Something missing at the statement's end (a `;` at a line's end, say) is best
    // shown right after the last token, not on the next line or token.
    let (back, crossed_line) = scan::back_over_trivia(source, comments, at);
    let span = if at >= statement.end || crossed_line {
        let p = back.clamp(statement.start, statement.end.max(statement.start));
        Span::new(p, p)
    } else {
        // The whole offending word, or the single character (none for a blank).
        let len = token_at(source, at)
            .filter(|t| !t.trim().is_empty())
            .map_or(0, str::len);
        Span::new(at, (at + len).min(statement.end).max(at))
    };
    SyntaxError::new(kind, message, span, statement)
}

// ---- AST building -----------------------------------------------------------------

#[cfg(test)]
mod tests {
    use super::*;
    use crate::build::span_of;

    /// The statement-by-statement driver and the grammar's own whole-file rule agree
    /// on the examples: same statements, same spans.
    #[test]
    fn driver_agrees_with_the_whole_file_rule() {
        for src in [
            include_str!("../../../examples/thesis/hop.egraph"),
            include_str!("../../../examples/thesis/hop_loose_hip.egraph"),
            include_str!("../../../examples/thesis/hop_loose_hip_balance.egraph"),
        ] {
            let whole = EventGraphParser::parse(Rule::file, src);
            let Ok(mut whole) = whole else {
                panic!("the file rule rejects an example")
            };
            let spans: Vec<Span> = whole
                .next()
                .map(|f| {
                    f.into_inner()
                        .filter(|p| p.as_rule() == Rule::statement)
                        .map(|p| span_of(&p, 0))
                        .collect()
                })
                .unwrap_or_default();
            let file = parse(src);
            assert!(file.errors.is_empty());
            let driver: Vec<Span> = file.items.iter().map(Item::span).collect();
            assert_eq!(driver, spans);
        }
    }

    /// Writes the generated 1,000- and 10,000-node graphs (the speed target's inputs)
    /// for timing `egc check` by hand: `cargo test --lib write_generated_graph --
    /// --ignored`, then `egc check` the paths it prints.
    #[test]
    #[ignore = "writes files for manual timing"]
    fn write_generated_graph() {
        for n in [1_000, 10_000] {
            let path = std::env::temp_dir().join(format!("egc_graph_{n}.egraph"));
            let source = crate::testgen::graph(n);
            assert!(parse(&source).errors.is_empty());
            assert!(std::fs::write(&path, source).is_ok());
            println!("{}", path.display());
        }
    }

    /// A long file, broken statements and blocks among its good ones, parses the same on
    /// several threads as on one.
    #[test]
    fn threads_change_nothing() {
        let mut source = String::new();
        for (i, line) in crate::testgen::graph(1_000).lines().enumerate() {
            source.push_str(line);
            source.push('\n');
            match i % 97 {
                13 => source.push_str("event E when ;\n"),
                41 => source.push_str("learn { generations = 3; bad = ; }\n"),
                60 => source.push_str("control C on u1 = bell(width_b: (1;\n"),
                _ => {}
            }
        }
        let one = parse_on(&source, 1);
        assert!(one.items.len() > PARALLEL_MIN && one.errors.len() > 20);
        for threads in [2, 3, 8] {
            assert!(parse_on(&source, threads) == one, "{threads} threads");
        }
    }

    #[test]
    fn one_of_lists_like_prose() {
        assert_eq!(one_of(&["a"]), "a");
        assert_eq!(one_of(&["a", "b"]), "a or b");
        assert_eq!(one_of(&["a", "b", "c"]), "a, b or c");
    }
}
