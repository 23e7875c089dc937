//! The URDF text as an XML tree with positions: where each link and joint is written,
//! the checks that give `urdf-rs`'s rejections a place in the file, and the warnings for
//! what the simulator leaves out.

use egc_diag::problems::urdf::{
    CalibrationIgnored, CoulombFrictionIgnored, ElementTwice, EmptyGeometry, GazeboIgnored,
    MalformedXml, MeshCollisionIgnored, MimicIgnored, MissingAttribute, MissingElement,
    NestedTooDeep, NotARobotElement, NotNumbers, NumberIsNan, NumberNotFinite, QuaternionBefore11,
    SafetyControllerIgnored, SecondShape, SizeNotPositive, TransmissionIgnored,
    UnknownElementIgnored, UnknownGeometry, UnknownUrdfJointType, UnsupportedJointType,
};
use egc_diag::{Diagnostic, Span};
use roxmltree::{Document, Node};

/// Parses the XML (not yet the URDF); a malformed file is an error at the place the XML
/// parser stopped.
pub(super) fn parse(text: &str) -> Result<Document<'_>, Vec<Diagnostic>> {
    let options = roxmltree::ParsingOptions {
        allow_dtd: true,
        ..roxmltree::ParsingOptions::default()
    };
    Document::parse_with_options(text, options).map_err(|e| {
        let pos = e.pos();
        let at = byte_offset(text, pos.row, pos.col);
        let end = text[at..].chars().next().map_or(at, |c| at + c.len_utf8());
        vec![
            MalformedXml {
                why: e.to_string(),
                span: Span::new(at, end),
            }
            .into(),
        ]
    })
}

/// Whether `text` is meant as a URDF file: its first element, after the XML declaration,
/// comments, processing instructions and a document type, is a `<robot>` (with or without
/// a namespace prefix), whatever follows it. Only such a file's text is shown in a
/// diagnostic: one that is not (a key, a password file) is named, never quoted.
pub(super) fn declares_robot(text: &str) -> bool {
    fn skip_past<'t>(from: &'t str, end: &str) -> Option<&'t str> {
        from.find(end).map(|i| &from[i + end.len()..])
    }
    let mut rest = text.strip_prefix('\u{feff}').unwrap_or(text);
    loop {
        rest = rest.trim_start();
        let next = if rest.starts_with("<?") {
            skip_past(rest, "?>")
        } else if rest.starts_with("<!--") {
            skip_past(rest, "-->")
        } else if rest.starts_with("<!DOCTYPE") {
            // An internal subset `[...]` may hold `>`: past its `]` first.
            let close = rest.find('>');
            match rest.find('[') {
                Some(open) if close.is_none_or(|c| open < c) => {
                    skip_past(rest, "]").and_then(|r| skip_past(r, ">"))
                }
                _ => skip_past(rest, ">"),
            }
        } else {
            break;
        };
        match next {
            Some(r) => rest = r,
            None => return false,
        }
    }
    let Some(tag) = rest.strip_prefix('<') else {
        return false;
    };
    let end = tag
        .find(|c: char| c.is_whitespace() || c == '>' || c == '/')
        .unwrap_or(tag.len());
    let name = &tag[..end];
    let local = name.rsplit_once(':').map_or(name, |(_, local)| local);
    local == "robot" && end < tag.len()
}

/// How deep elements may nest. A URDF file needs about six levels; the bound keeps
/// `urdf-rs`, which walks the tree recursively, within its stack on any input.
const MAX_DEPTH: usize = 64;

/// The first element nested deeper than [`MAX_DEPTH`], as an error.
fn too_deep(doc: &Document<'_>) -> Option<Diagnostic> {
    // Depths by node id: a node's parent comes before it in document order.
    let mut depth = vec![0_usize; doc.descendants().count() + 1];
    for node in doc.descendants() {
        let d = node
            .parent()
            .map_or(0, |p| depth[p.id().get() as usize] + 1);
        depth[node.id().get() as usize] = d;
        if d > MAX_DEPTH && node.is_element() {
            return Some(
                NestedTooDeep {
                    max: MAX_DEPTH,
                    span: tag_span(node),
                }
                .into(),
            );
        }
    }
    None
}

/// The URDF version of `<robot version="MAJOR.MINOR">`; 1.0 when it is absent or
/// malformed, as `urdf-rs` and urdfdom read it.
fn version(robot: Node<'_, '_>) -> (u32, u32) {
    robot
        .attribute("version")
        .and_then(|v| v.trim().split_once('.'))
        .and_then(|(major, minor)| Some((major.parse().ok()?, minor.parse().ok()?)))
        .unwrap_or((1, 0))
}

/// The byte offset of a 1-based row and column (counted in characters), clamped to the
/// text.
fn byte_offset(text: &str, row: u32, col: u32) -> usize {
    let line_start: usize = text
        .split_inclusive('\n')
        .take(row.saturating_sub(1) as usize)
        .map(str::len)
        .sum();
    let line = &text[line_start.min(text.len())..];
    let within = line
        .char_indices()
        .nth(col.saturating_sub(1) as usize)
        .map_or(line.len(), |(i, _)| i);
    (line_start + within).min(text.len())
}

/// The robot element and its links and joints in document order (the order `urdf-rs`
/// lists them in), once the checks below have passed.
pub(super) struct File<'a, 'input> {
    pub robot: Node<'a, 'input>,
    pub links: Vec<Node<'a, 'input>>,
    pub joints: Vec<Node<'a, 'input>>,
}

impl<'a, 'input> File<'a, 'input> {
    pub(super) fn new(doc: &'a Document<'input>) -> Result<Self, Vec<Diagnostic>> {
        let robot = doc.root_element();
        if !robot.has_tag_name("robot") {
            return Err(vec![
                NotARobotElement {
                    tag: robot.tag_name().name().to_string(),
                    span: tag_span(robot),
                }
                .into(),
            ]);
        }
        if let Some(deep) = too_deep(doc) {
            return Err(vec![deep]);
        }
        let mut check = Checker {
            errors: Vec::new(),
            version_1_2: version(robot) >= (1, 2),
        };
        let links: Vec<_> = elements(robot, "link").collect();
        let joints: Vec<_> = elements(robot, "joint").collect();
        for &link in &links {
            check.link(link);
        }
        for &joint in &joints {
            check.joint(joint);
        }
        for material in elements(robot, "material") {
            check.material(material);
        }
        if check.errors.is_empty() {
            Ok(File {
                robot,
                links,
                joints,
            })
        } else {
            Err(check.errors)
        }
    }
}

/// The child elements of `node` called `tag`.
pub(super) fn elements<'a, 'input>(
    node: Node<'a, 'input>,
    tag: &'static str,
) -> impl Iterator<Item = Node<'a, 'input>> {
    node.children().filter(move |c| c.has_tag_name(tag))
}

/// The first child element of `node` called `tag`.
pub(super) fn element<'a, 'input>(
    node: Node<'a, 'input>,
    tag: &'static str,
) -> Option<Node<'a, 'input>> {
    elements(node, tag).next()
}

/// The element's tag name after its `<`: short, and where the element begins.
pub(super) fn tag_span(node: Node<'_, '_>) -> Span {
    let start = node.range().start + 1;
    Span::new(start, start + node.tag_name().name().len())
}

/// The value of the attribute `name`, or the element's tag when it has none.
pub(super) fn attr_span(node: Node<'_, '_>, name: &str) -> Span {
    node.attribute_node(name).map_or_else(
        || tag_span(node),
        |a| Span::new(a.range_value().start, a.range_value().end),
    )
}

/// What a number may be.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Number {
    /// Any finite number.
    Finite,
    /// A finite number > 0 (sizes).
    Positive,
    /// A number that may be infinite (limits), but not NaN.
    Extended,
}

/// The checks of the tree, collecting every error.
struct Checker {
    errors: Vec<Diagnostic>,
    /// URDF >= 1.2 defaults a `<limit>`'s `velocity`.
    version_1_2: bool,
}

impl Checker {
    fn error(&mut self, diagnostic: impl Into<Diagnostic>) {
        self.errors.push(diagnostic.into());
    }

    /// An attribute the element must have.
    fn required<'a>(&mut self, node: Node<'a, '_>, attr: &str) -> Option<&'a str> {
        let value = node.attribute(attr);
        if value.is_none() {
            self.error(MissingAttribute {
                element: node.tag_name().name().to_string(),
                attr: attr.to_string(),
                span: tag_span(node),
            });
        }
        value
    }

    /// `count` numbers, if the attribute is there.
    fn numbers(&mut self, node: Node<'_, '_>, attr: &str, count: usize, kind: Number) {
        let Some(value) = node.attribute(attr) else {
            return;
        };
        let parsed: Vec<Option<f64>> = value
            .split_whitespace()
            .map(|w| w.parse::<f64>().ok())
            .collect();
        let well_formed = parsed.len() == count && parsed.iter().all(Option::is_some);
        let numbers = parsed.iter().flatten();
        let (attr, span, value) = (attr.to_string(), attr_span(node, attr), value.to_string());
        if !well_formed {
            self.error(NotNumbers {
                attr,
                count,
                value,
                span,
            });
        } else if numbers.clone().any(|x| x.is_nan()) {
            self.error(NumberIsNan { attr, value, span });
        } else if kind != Number::Extended && numbers.clone().any(|x| x.is_infinite()) {
            self.error(NumberNotFinite { attr, value, span });
        } else if kind == Number::Positive && numbers.clone().any(|&x| x <= 0.0) {
            self.error(SizeNotPositive { attr, value, span });
        }
    }

    /// The children of `node` that may appear once, do.
    fn at_most_once(&mut self, node: Node<'_, '_>, tags: &[&'static str]) {
        for &tag in tags {
            if let Some(again) = elements(node, tag).nth(1) {
                self.error(ElementTwice {
                    element: node.tag_name().name().to_string(),
                    tag: tag.to_string(),
                    span: tag_span(again),
                });
            }
        }
    }

    fn origin(&mut self, node: Node<'_, '_>) {
        if let Some(origin) = element(node, "origin") {
            self.numbers(origin, "xyz", 3, Number::Finite);
            self.numbers(origin, "rpy", 3, Number::Finite);
            self.numbers(origin, "quat_xyzw", 4, Number::Finite);
        }
    }

    fn link(&mut self, link: Node<'_, '_>) {
        self.required(link, "name");
        self.at_most_once(link, &["inertial"]);
        if let Some(inertial) = element(link, "inertial") {
            self.at_most_once(inertial, &["origin", "mass", "inertia"]);
            self.origin(inertial);
            match element(inertial, "mass") {
                Some(mass) => {
                    if self.required(mass, "value").is_some() {
                        self.numbers(mass, "value", 1, Number::Finite);
                    }
                }
                None => self.error(missing(inertial, "mass")),
            }
            match element(inertial, "inertia") {
                Some(inertia) => {
                    for attr in ["ixx", "ixy", "ixz", "iyy", "iyz", "izz"] {
                        if self.required(inertia, attr).is_some() {
                            self.numbers(inertia, attr, 1, Number::Finite);
                        }
                    }
                }
                None => self.error(missing(inertial, "inertia")),
            }
        }
        for collision in elements(link, "collision") {
            self.body(collision, Number::Positive);
        }
        for visual in elements(link, "visual") {
            // Ignored, but `urdf-rs` reads it all the same.
            self.body(visual, Number::Finite);
            if let Some(material) = element(visual, "material") {
                self.material(material);
            }
        }
    }

    /// A `<collision>` or `<visual>`: an origin and one geometry.
    fn body(&mut self, body: Node<'_, '_>, size: Number) {
        self.at_most_once(body, &["origin", "geometry"]);
        self.origin(body);
        let Some(geometry) = element(body, "geometry") else {
            self.error(missing(body, "geometry"));
            return;
        };
        let mut shapes = geometry.children().filter(Node::is_element);
        let Some(shape) = shapes.next() else {
            self.error(EmptyGeometry {
                span: tag_span(geometry),
            });
            return;
        };
        if let Some(extra) = shapes.next() {
            self.error(SecondShape {
                span: tag_span(extra),
            });
        }
        let attrs: &[(&str, usize)] = match shape.tag_name().name() {
            "sphere" => &[("radius", 1)],
            "box" => &[("size", 3)],
            "cylinder" | "capsule" => &[("radius", 1), ("length", 1)],
            "mesh" => {
                self.required(shape, "filename");
                self.numbers(shape, "scale", 3, Number::Finite);
                &[]
            }
            other => {
                self.error(UnknownGeometry {
                    tag: other.to_string(),
                    span: tag_span(shape),
                });
                &[]
            }
        };
        for &(attr, count) in attrs {
            if self.required(shape, attr).is_some() {
                self.numbers(shape, attr, count, size);
            }
        }
    }

    fn material(&mut self, material: Node<'_, '_>) {
        if let Some(color) = element(material, "color") {
            self.numbers(color, "rgba", 4, Number::Finite);
        }
    }

    fn joint(&mut self, joint: Node<'_, '_>) {
        self.required(joint, "name");
        if let Some(kind) = self.required(joint, "type") {
            match kind {
                "revolute" | "continuous" | "prismatic" | "fixed" => {}
                "floating" | "planar" | "spherical" => self.error(UnsupportedJointType {
                    kind: kind.to_string(),
                    span: attr_span(joint, "type"),
                }),
                other => self.error(UnknownUrdfJointType {
                    kind: other.to_string(),
                    span: attr_span(joint, "type"),
                }),
            }
        }
        self.at_most_once(
            joint,
            &[
                "origin", "parent", "child", "axis", "limit", "dynamics", "mimic",
            ],
        );
        self.origin(joint);
        for end in ["parent", "child"] {
            match element(joint, end) {
                Some(node) => {
                    self.required(node, "link");
                }
                None => self.error(missing(joint, end)),
            }
        }
        if let Some(axis) = element(joint, "axis")
            && self.required(axis, "xyz").is_some()
        {
            self.numbers(axis, "xyz", 3, Number::Finite);
        }
        if let Some(limit) = element(joint, "limit") {
            for attr in ["lower", "upper", "effort", "velocity"] {
                self.numbers(limit, attr, 1, Number::Extended);
            }
            if !self.version_1_2 {
                self.required(limit, "velocity");
            }
        }
        if let Some(dynamics) = element(joint, "dynamics") {
            for attr in ["damping", "friction"] {
                self.numbers(dynamics, attr, 1, Number::Finite);
            }
        }
        if let Some(mimic) = element(joint, "mimic") {
            self.required(mimic, "joint");
            for attr in ["multiplier", "offset"] {
                self.numbers(mimic, attr, 1, Number::Finite);
            }
        }
        if let Some(safety) = element(joint, "safety_controller") {
            self.required(safety, "k_velocity");
            for attr in [
                "soft_lower_limit",
                "soft_upper_limit",
                "k_position",
                "k_velocity",
            ] {
                self.numbers(safety, attr, 1, Number::Extended);
            }
        }
        if let Some(calibration) = element(joint, "calibration") {
            for attr in ["rising", "falling"] {
                self.numbers(calibration, attr, 1, Number::Finite);
            }
        }
    }
}

/// `<parent>` lacks the child element `<tag>`.
fn missing(parent: Node<'_, '_>, tag: &str) -> MissingElement {
    MissingElement {
        element: parent.tag_name().name().to_string(),
        tag: tag.to_string(),
        span: tag_span(parent),
    }
}

/// The warnings for what is read but has no part in the simulation. (Visual elements
/// and materials are left out without one: they only draw the robot.)
pub(super) fn unsupported(file: &File<'_, '_>) -> Vec<Diagnostic> {
    let mut warnings: Vec<Diagnostic> = Vec::new();
    if version(file.robot) < (1, 1) {
        let quaternions = file
            .robot
            .descendants()
            .filter(|n| n.has_tag_name("origin") && n.has_attribute("quat_xyzw"));
        for origin in quaternions {
            warnings.push(
                QuaternionBefore11 {
                    span: attr_span(origin, "quat_xyzw"),
                }
                .into(),
            );
        }
    }
    for child in file.robot.children().filter(Node::is_element) {
        match child.tag_name().name() {
            "link" | "joint" | "material" => {}
            "transmission" => warnings.push(
                TransmissionIgnored {
                    span: tag_span(child),
                }
                .into(),
            ),
            "gazebo" => warnings.push(
                GazeboIgnored {
                    span: tag_span(child),
                }
                .into(),
            ),
            other => warnings.push(unknown(child, other)),
        }
    }
    for &link in &file.links {
        let name = link.attribute("name").unwrap_or_default();
        for child in link.children().filter(Node::is_element) {
            match child.tag_name().name() {
                "inertial" | "visual" => {}
                "collision" => {
                    let mesh = element(child, "geometry").and_then(|g| element(g, "mesh"));
                    if let Some(mesh) = mesh {
                        warnings.push(
                            MeshCollisionIgnored {
                                link: name.to_string(),
                                span: tag_span(mesh),
                            }
                            .into(),
                        );
                    }
                }
                other => warnings.push(unknown(child, other)),
            }
        }
    }
    // `effort` and `velocity` are required of every `<limit>` (URDF's schema), so a
    // warning on them would be on every valid file: they are read past, as
    // docs/robots.md says (the torques a controller applies are not clipped to them).
    for &joint in &file.joints {
        let name = joint.attribute("name").unwrap_or_default();
        for child in joint.children().filter(Node::is_element) {
            match child.tag_name().name() {
                "origin" | "parent" | "child" | "axis" | "limit" => {}
                "dynamics" => {
                    let friction = child
                        .attribute("friction")
                        .and_then(|f| f.trim().parse::<f64>().ok());
                    if friction.is_some_and(|f| f != 0.0) {
                        warnings.push(
                            CoulombFrictionIgnored {
                                joint: name.to_string(),
                                span: attr_span(child, "friction"),
                            }
                            .into(),
                        );
                    }
                }
                "mimic" => warnings.push(
                    MimicIgnored {
                        joint: name.to_string(),
                        span: tag_span(child),
                    }
                    .into(),
                ),
                "safety_controller" => warnings.push(
                    SafetyControllerIgnored {
                        joint: name.to_string(),
                        span: tag_span(child),
                    }
                    .into(),
                ),
                "calibration" => warnings.push(
                    CalibrationIgnored {
                        joint: name.to_string(),
                        span: tag_span(child),
                    }
                    .into(),
                ),
                other => warnings.push(unknown(child, other)),
            }
        }
    }
    warnings
}

fn unknown(node: Node<'_, '_>, tag: &str) -> Diagnostic {
    UnknownElementIgnored {
        tag: tag.to_string(),
        span: tag_span(node),
    }
    .into()
}
