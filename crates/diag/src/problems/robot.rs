//! A robot block's problems: its properties' values (EG140), its names, its tree.

use super::ticked;
use crate::Span;

/// Where the robot properties are explained, for the helps that have nothing shorter.
const SEE_ROBOTS: &str = "see the robot properties in docs/robots.md";

crate::problems! {
    /// A `shape:` that is not one of the four shape calls.
    struct BadShape { span: Span }
        = error(BAD_ROBOT_VALUE)
        message("a shape is `sphere(r)`, `cylinder(r, l)`, `capsule(r, l)` or `box(x, y, z)`")
        label(span, "bad value")
        help("sizes in metres; a cylinder or capsule lies along the link's z axis");

    /// A shape call of an unknown name; the help is the nearest names or the list.
    struct UnknownShape { name: String, span: Span, suggestion: String }
        = error(BAD_ROBOT_VALUE)
        message("unknown shape `{name}`")
        label(span, "not a shape")
        help("{suggestion}");

    /// A shape's size, as the message writes it, that is not > 0.
    struct ShapeSizeNotPositive { span: Span, value: String }
        = error(BAD_ROBOT_VALUE)
        message("a shape's size must be > 0, not {value}")
        label(span, "bad value")
        help("sizes are in metres");

    /// A mass above the simulator's bound.
    struct MassTooLarge { span: Span, max: f64 }
        = error(BAD_ROBOT_VALUE)
        message("`mass` must be at most {max:e} kg")
        label(span, "bad value")
        help("{SEE_ROBOTS}");

    /// An `inertia` no solid has (`why` says which inequality fails).
    struct ImpossibleInertia { span: Span, why: String, hint: &'static str }
        = error(BAD_ROBOT_VALUE)
        message("the inertia is impossible: {why}")
        label(span, "bad value")
        help("{hint}");

    /// A shape whose solid inertia, at the link's mass, is impossible.
    struct ImpossibleShapeInertia { span: Span, mass: String, why: String }
        = error(BAD_ROBOT_VALUE)
        message("the inertia of this shape as a solid of {mass} kg is impossible: {why}")
        label(span, "bad value")
        help("give the link an `inertia`, or a smaller shape");

    /// A link without `mass`.
    struct LinkWithoutMass { link: String, span: Span }
        = error(BAD_ROBOT_VALUE)
        message("link `{link}` has no mass")
        label(span, "needs `mass: KG`")
        help("every link has a mass > 0, e.g. `mass: 1.2`");

    /// A link whose inertia nothing gives.
    struct LinkWithoutInertia { link: String, span: Span }
        = error(BAD_ROBOT_VALUE)
        message("link `{link}` has neither a shape nor an inertia")
        label(span, "its inertia is unknown")
        help("give it a `shape: ...` (its inertia is then the solid shape's) or `inertia: [ixx, iyy, izz]`");

    /// A joint `type:` that is none of `kinds`.
    struct UnknownJointType { span: Span, kinds: &'static [&'static str] }
        = error(BAD_ROBOT_VALUE)
        message("unknown joint type")
        label(span, "bad value")
        help("a joint's type is one of {}", ticked(kinds));

    /// A joint axis of length zero.
    struct ZeroAxis { span: Span }
        = error(BAD_ROBOT_VALUE)
        message("a joint's axis cannot be zero")
        label(span, "bad value")
        help("write the direction it turns about, e.g. `[0, 1, 0]`");

    /// A joint range `[lo, hi]` with lo > hi, as the message writes them.
    struct EmptyRange { span: Span, lo: String, hi: String }
        = error(BAD_ROBOT_VALUE)
        message("the range [{lo}, {hi}] is empty")
        label(span, "bad value")
        help("write `[lo, hi]` with lo <= hi");

    /// A `range` on a continuous joint.
    struct ContinuousWithRange { span: Span }
        = error(BAD_ROBOT_VALUE)
        message("a continuous joint has no range")
        label(span, "bad value")
        help("remove the range, or make the joint `revolute`");

    /// A link or joint named as the whole robot's state is (`com`, `floor`, ...).
    struct ReservedPartName { name: String, span: Span }
        = error(BAD_ROBOT_VALUE)
        message("`{name}` cannot name a link or a joint")
        label(span, "a reserved name")
        help("`{name}.…` reads the whole robot or the world; choose another name");

    /// A `base:` that is neither `floating` nor `fixed`.
    struct BadBase { span: Span }
        = error(BAD_ROBOT_VALUE)
        message("`base` is `floating` or `fixed`")
        label(span, "bad value")
        help("`floating`: the root link flies and falls; `fixed`: it is bolted to the world");

    /// A number (or, `in_vector`, one of a vector's numbers) that is not finite.
    struct NotFinite { name: String, span: Span, value: String, in_vector: bool }
        = error(BAD_ROBOT_VALUE)
        message("`{name}` must be finite, not {value}")
        label(span, "bad value")
        help("{}", if in_vector { "write finite numbers" } else { "write a finite number" });

    /// A vector where a property takes one number.
    struct NumberNotVector { name: String, span: Span }
        = error(BAD_ROBOT_VALUE)
        message("`{name}` takes a number, not a vector")
        label(span, "bad value")
        help("write one number");

    /// A number of the wrong sign: `need` is `> 0` or `>= 0`.
    struct WrongSign { name: String, span: Span, need: &'static str, value: String }
        = error(BAD_ROBOT_VALUE)
        message("`{name}` must be {need}, not {value}")
        label(span, "bad value")
        help("{SEE_ROBOTS}");

    /// A vector of a length not among `lens`.
    struct VectorLength { name: String, span: Span, lens: Vec<usize>, len: usize }
        = error(BAD_ROBOT_VALUE)
        message("`{name}` takes {} numbers, not {len}",
            lens.iter().map(|n| n.to_string()).collect::<Vec<_>>().join(" or "))
        label(span, "bad value")
        help("write `[x, y, z]`");

    /// A number where a property takes a vector.
    struct VectorNotNumber { name: String, span: Span }
        = error(BAD_ROBOT_VALUE)
        message("`{name}` takes a vector `[x, y, z]`")
        label(span, "bad value")
        help("write `[x, y, z]`");

    /// `at [x, y, z]` on a property other than a shape.
    struct AtNotShape { name: String, span: Span }
        = error(BAD_ROBOT_VALUE)
        message("`{name}` takes no `at`")
        label(span, "bad value")
        help("only a `shape` is placed with `at [x, y, z]`");

    /// A property a link or joint (`what`) does not have.
    struct UnknownPartProperty { what: &'static str, name: String, span: Span, suggestion: String }
        = error(UNKNOWN_ROBOT_PROPERTY)
        message("a {what} has no property `{name}`")
        label(span, "unknown property")
        help("{suggestion}");

    /// A robot block's setting that is not `base`.
    struct UnknownRobotSetting { key: String, span: Span, suggestion: String }
        = error(UNKNOWN_ROBOT_PROPERTY)
        message("unknown robot setting `{key}`")
        label(span, "not a robot setting")
        help("{suggestion}");

    /// A name given to two parts (links and joints share one namespace).
    struct DuplicatePartName { name: String, robot: String, span: Span, first: Span }
        = error(DUPLICATE_NAME)
        message("`{name}` names two parts of robot `{robot}`")
        label(span, "declared again here")
        secondary(first, "first declared here")
        help("links and joints share one namespace: rename one of them");

    /// A joint's parent or child that is no link of the robot.
    struct UnknownLink { robot: String, link: String, span: Span, suggestion: String }
        = error(ROBOT_NOT_TREE)
        message("robot `{robot}` has no link `{link}`")
        label(span, "unknown link")
        help("{suggestion}");

    /// A link that two joints have as their child.
    struct TwoParents { link: String, span: Span, first: Span }
        = error(ROBOT_NOT_TREE)
        message("link `{link}` is the child of two joints")
        label(span, "second parent joint")
        secondary(first, "first parent joint")
        help("in a tree every link but the root hangs from one joint");

    /// More than one link that hangs from no joint: `span` is one, `others` the rest.
    struct RootLinks { robot: String, count: usize, span: Span, others: Vec<Span> }
        = error(ROBOT_NOT_TREE)
        message("robot `{robot}` has {count} root links")
        label(span, "hangs from no joint")
        more(others.iter().map(|&s| crate::Label::new(s, "also a root")))
        help("join every link but one to a parent with a `joint`");

    /// A joint whose parent and child are one link.
    struct JointToItself { joint: String, link: String, span: Span }
        = error(ROBOT_NOT_TREE)
        message("joint `{joint}` joins link `{link}` to itself")
        label(span, "the same link")
        help("a joint joins a parent link to a child link");

    /// A robot block without links.
    struct NoLinks { robot: String, span: Span }
        = error(ROBOT_NOT_TREE)
        message("robot `{robot}` has no link")
        label(span, "no `link` in it")
        help("declare its links: `link body (mass: 1, shape: box(0.2, 0.2, 0.1));`");

    /// Every link has a parent: the joints go round.
    struct NoRootLink { robot: String, span: Span }
        = error(ROBOT_NOT_TREE)
        message("the joints of robot `{robot}` form a cycle")
        label(span, "no root link")
        help("a tree has one link that hangs from no joint");

    /// A link the root does not reach, on a cycle of joints.
    struct LinkOnCycle { link: String, span: Span }
        = error(ROBOT_NOT_TREE)
        message("link `{link}` is on a cycle of joints")
        label(span, "not reachable from the root")
        help("a tree has no loops: remove one joint of the cycle");

    /// A robot file that cannot be read, or is not a URDF file: `hint` replaces the
    /// help, which otherwise says where a relative path starts.
    struct CannotReadRobot {
        robot: String,
        path: String,
        why: String,
        span: Span,
        label: &'static str,
        hint: Option<&'static str>,
    }
        = error(ROBOT_IMPORT)
        message("cannot read robot `{robot}` from `{path}`: {why}")
        label(span, "{label}")
        help_opt(match hint {
            Some(hint) => Some(hint.to_string()),
            None if std::path::Path::new(&path).is_absolute() => None,
            None => Some("the path is relative to the directory of this file".to_string()),
        });

    /// A URDF file with errors, said on the statement that reads it.
    struct UrdfHasErrors { robot: String, path: String, count: usize, span: Span }
        = error(ROBOT_IMPORT)
        message("robot `{robot}`: `{path}` has {count} error{}", if count == 1 { "" } else { "s" })
        label(span, "read from here")
        help("the errors are reported on the URDF file");
}
