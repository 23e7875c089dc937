//! A URDF file's problems, each pointing into the file: errors (EG142) that keep the
//! robot from being read, and warnings (EG203) for what is read but not simulated.

use super::ticked_all;
use crate::Span;

crate::problems! {
    /// What `urdf-rs` rejects that the XML checks did not catch.
    struct NotUrdf { why: String, span: Span }
        = error(ROBOT_IMPORT)
        message("not a valid URDF robot: {why}")
        label(span, "in this robot");

    /// Text that is not XML, at the place the XML parser stopped.
    struct MalformedXml { why: String, span: Span }
        = error(ROBOT_IMPORT)
        message("malformed XML: {why}")
        label(span, "here");

    /// An element nested deeper than `max`.
    struct NestedTooDeep { max: usize, span: Span }
        = error(ROBOT_IMPORT)
        message("elements are nested more than {max} deep")
        label(span, "too deep");

    /// A first element that is not `<robot>`.
    struct NotARobotElement { tag: String, span: Span }
        = error(ROBOT_IMPORT)
        message("a URDF file holds a `<robot>`, not a `<{tag}>`")
        label(span, "expected `robot`");

    /// An element without an attribute it must have.
    struct MissingAttribute { element: String, attr: String, span: Span }
        = error(ROBOT_IMPORT)
        message("`<{element}>` needs a `{attr}` attribute")
        label(span, "no `{attr}`");

    /// An element without a child element it must have.
    struct MissingElement { element: String, tag: String, span: Span }
        = error(ROBOT_IMPORT)
        message("`<{element}>` needs a `<{tag}>`")
        label(span, "no `<{tag}>` in it");

    /// An attribute that is not `count` numbers separated by spaces.
    struct NotNumbers { attr: String, count: usize, value: String, span: Span }
        = error(ROBOT_IMPORT)
        message("`{attr}` must be {}", if count == 1 {
            "a number".to_string()
        } else {
            format!("{count} numbers separated by spaces")
        })
        label(span, "`{value}`");

    /// A number that is NaN.
    struct NumberIsNan { attr: String, value: String, span: Span }
        = error(ROBOT_IMPORT)
        message("`{attr}` must not be NaN")
        label(span, "`{value}`");

    /// An infinite number where only finite ones are meant.
    struct NumberNotFinite { attr: String, value: String, span: Span }
        = error(ROBOT_IMPORT)
        message("`{attr}` must be finite")
        label(span, "`{value}`");

    /// A size that is not > 0.
    struct SizeNotPositive { attr: String, value: String, span: Span }
        = error(ROBOT_IMPORT)
        message("`{attr}` must be > 0")
        label(span, "`{value}`");

    /// A child element that may appear once, again.
    struct ElementTwice { element: String, tag: String, span: Span }
        = error(ROBOT_IMPORT)
        message("`<{element}>` has more than one `<{tag}>`")
        label(span, "again here");

    /// A `<geometry>` without a shape.
    struct EmptyGeometry { span: Span }
        = error(ROBOT_IMPORT)
        message("`<geometry>` is empty")
        label(span, "no shape in it")
        help("give it one `<sphere>`, `<box>`, `<cylinder>` or `<capsule>`");

    /// A `<geometry>` with a second shape.
    struct SecondShape { span: Span }
        = error(ROBOT_IMPORT)
        message("`<geometry>` holds one shape")
        label(span, "a second shape");

    /// A geometry element that is no URDF shape.
    struct UnknownGeometry { tag: String, span: Span }
        = error(ROBOT_IMPORT)
        message("unknown geometry `<{tag}>`")
        label(span, "not a URDF shape")
        help("the shapes are `<sphere>`, `<box>`, `<cylinder>`, `<capsule>` and `<mesh>`");

    /// A joint type of URDF that the simulator has not.
    struct UnsupportedJointType { kind: String, span: Span }
        = error(ROBOT_IMPORT)
        message("joints of type `{kind}` are not supported")
        label(span, "not supported")
        help("a joint here is revolute, continuous, prismatic or fixed; a free-flying root \
              needs no joint (the root link floats)");

    /// A joint type that URDF has not.
    struct UnknownUrdfJointType { kind: String, span: Span }
        = error(ROBOT_IMPORT)
        message("unknown joint type `{kind}`")
        label(span, "not a URDF joint type")
        help("the types are revolute, continuous, prismatic and fixed");

    /// `quat_xyzw`, which URDF reads from version 1.1 on.
    struct QuaternionBefore11 { span: Span }
        = warning(ROBOT_IMPORT_PARTIAL)
        message("`quat_xyzw` is ignored before URDF 1.1")
        label(span, "ignored")
        help("write `<robot version=\"1.1\" ...>`, or give the orientation as `rpy`");

    /// A `<transmission>`.
    struct TransmissionIgnored { span: Span }
        = warning(ROBOT_IMPORT_PARTIAL)
        message("`<transmission>` is ignored")
        label(span, "ignored")
        help("the EventGraph's ports drive the joints directly (`JOINT.u`)");

    /// A `<gazebo>`.
    struct GazeboIgnored { span: Span }
        = warning(ROBOT_IMPORT_PARTIAL)
        message("`<gazebo>` extensions are ignored")
        label(span, "ignored");

    /// A mesh as a collision shape.
    struct MeshCollisionIgnored { link: String, span: Span }
        = warning(ROBOT_IMPORT_PARTIAL)
        message("link `{link}`: mesh collision geometry is ignored")
        label(span, "gives no contact")
        help("approximate the mesh with spheres, boxes, cylinders or capsules");

    /// A joint's `<dynamics friction>` other than 0.
    struct CoulombFrictionIgnored { joint: String, span: Span }
        = warning(ROBOT_IMPORT_PARTIAL)
        message("joint `{joint}`: Coulomb friction is ignored")
        label(span, "ignored")
        help("only `damping` (viscous friction) acts on the joint");

    /// A joint's `<mimic>`.
    struct MimicIgnored { joint: String, span: Span }
        = warning(ROBOT_IMPORT_PARTIAL)
        message("joint `{joint}`: `<mimic>` is ignored")
        label(span, "ignored")
        help("`{joint}` moves on its own, driven by `{joint}.u`");

    /// A joint's `<safety_controller>`.
    struct SafetyControllerIgnored { joint: String, span: Span }
        = warning(ROBOT_IMPORT_PARTIAL)
        message("joint `{joint}`: `<safety_controller>` is ignored")
        label(span, "ignored")
        help("the range's limit spring and damper bound the motion");

    /// A joint's `<calibration>`.
    struct CalibrationIgnored { joint: String, span: Span }
        = warning(ROBOT_IMPORT_PARTIAL)
        message("joint `{joint}`: `<calibration>` is ignored")
        label(span, "ignored");

    /// An element URDF does not have where it stands.
    struct UnknownElementIgnored { tag: String, span: Span }
        = warning(ROBOT_IMPORT_PARTIAL)
        message("unknown element `<{tag}>` is ignored")
        label(span, "ignored");

    /// The two readers of the file count different links or joints.
    struct ReadersDisagree { span: Span }
        = error(ROBOT_IMPORT)
        message("the URDF reader and the XML reader disagree about this robot's links and joints")
        label(span, "in this robot");

    /// A robot the checks let through that the simulator's own check refuses.
    struct NotSimulatable { why: String, span: Span }
        = error(ROBOT_IMPORT)
        message("not a robot the simulator can run: {why}")
        label(span, "this robot");

    /// A `<robot>` without links.
    struct NoUrdfLinks { span: Span }
        = error(ROBOT_IMPORT)
        message("the robot has no `<link>`")
        label(span, "no links in it");

    /// A second link or joint (`what`) of one name.
    struct DefinedTwice { what: &'static str, name: String, span: Span, first: Span }
        = error(ROBOT_IMPORT)
        message("{what} `{name}` is defined twice")
        label(span, "again here")
        secondary(first, "first here")
        help("give each {what} its own name");

    /// A name given to a link and to a joint.
    struct LinkAndJointName { name: String, span: Span, link: Span }
        = error(ROBOT_IMPORT)
        message("`{name}` names both a link and a joint")
        label(span, "this joint")
        secondary(link, "this link")
        help("state names would be ambiguous: rename the joint or the link");

    /// A joint's parent or child (`end`) that is no link.
    struct NoSuchLink { joint: String, link: String, end: &'static str, span: Span }
        = error(ROBOT_IMPORT)
        message("joint `{joint}`: no link called `{link}`")
        label(span, "unknown {end} link");

    /// A joint whose child is its parent.
    struct JointJoinsItself { joint: String, link: String, span: Span }
        = error(ROBOT_IMPORT)
        message("joint `{joint}` joins link `{link}` to itself")
        label(span, "the parent again");

    /// A link that is the child of two joints.
    struct SecondParent { link: String, first_joint: String, joint: String, span: Span, first: Span }
        = error(ROBOT_IMPORT)
        message("link `{link}` is the child of two joints, `{first_joint}` and `{joint}`")
        label(span, "a second parent")
        secondary(first, "the first")
        help("a URDF robot is a tree: every link but the root has one parent joint");

    /// Every link is a joint's child: the joints go round through `cycle`.
    struct NoUrdfRoot { cycle: Vec<String>, span: Span }
        = error(ROBOT_IMPORT)
        message("no root link: the joints form a cycle through {}", ticked_all(&cycle))
        label(span, "in this robot");

    /// More than one link that is no joint's child: `span` is the second of `roots`.
    struct SeveralRoots { roots: Vec<String>, span: Span }
        = error(ROBOT_IMPORT)
        message("several root links: {}", ticked_all(&roots))
        label(span, "no joint's child")
        help("a robot is one tree: join these links by joints (fixed, if they do not move)");

    /// A link the root does not reach, the joints above it going round through `cycle`.
    struct CycleApartFromRoot { cycle: Vec<String>, root: String, span: Span }
        = error(ROBOT_IMPORT)
        message("the joints form a cycle through {}, apart from the root `{root}`", ticked_all(&cycle))
        label(span, "not reached from the root");

    /// A moving joint from the `world` link.
    struct WorldJointMoves { joint: String, span: Span }
        = error(ROBOT_IMPORT)
        message("joint `{joint}` from `world` must be fixed")
        label(span, "moves")
        help("`world` bolts the robot to the ground; a moving first joint needs a base link \
              with a mass between them");

    /// A `world` link with other than one joint.
    struct WorldJoints { count: usize, span: Span }
        = error(ROBOT_IMPORT)
        message("`world` must have exactly one joint, not {count}")
        label(span, "the fixed base")
        help("join one base link to `world` by a fixed joint, and the rest to it");

    /// A robot of one link, without `<inertial>`.
    struct MasslessOnlyLink { link: String, span: Span }
        = error(ROBOT_IMPORT)
        message("the root link `{link}` has no `<inertial>`")
        label(span, "massless")
        help("a robot of one massless link has nothing to simulate: give it an `<inertial>`");

    /// A root without `<inertial>`, made a fixed base's mount.
    struct MasslessRoot { link: String, span: Span }
        = warning(ROBOT_IMPORT_PARTIAL)
        message("the root link `{link}` has no `<inertial>`: the robot is bolted to the world at it")
        label(span, "a fixed base")
        help("a massless root is a fixed base (`base = floating` is refused); give it an \
              `<inertial>` for a robot that flies");

    /// A link without `<inertial>` that a moving joint moves.
    struct MasslessMoved { link: String, joint: String, span: Span }
        = error(ROBOT_IMPORT)
        message("link `{link}` has no `<inertial>`, and joint `{joint}` moves it")
        label(span, "massless")
        help("a massless link cannot be simulated: give it an `<inertial>`");

    /// A link without `<inertial>` merged into its parent through a fixed joint.
    struct MasslessMerged { link: String, parent: String, joint: String, span: Span }
        = warning(ROBOT_IMPORT_PARTIAL)
        message("link `{link}` has no `<inertial>`: merged into `{parent}` through fixed joint `{joint}`")
        label(span, "massless")
        help("its shapes and child joints belong to `{parent}` now; `{link}` and `{joint}` have \
              no state names");

    /// A mass that is not > 0.
    struct MassNotPositive { link: String, span: Span }
        = error(ROBOT_IMPORT)
        message("link `{link}`: the mass must be > 0")
        label(span, "not > 0")
        help("remove the `<inertial>` of a link that only marks a frame: a fixed joint then \
              merges it into its parent");

    /// A mass above the simulator's bound, `max`.
    struct LinkMassTooLarge { link: String, max: f64, span: Span }
        = error(ROBOT_IMPORT)
        message("link `{link}`: the mass must be at most {max:e} kg")
        label(span, "too large");

    /// An inertia no rigid body has (`why` says which rule fails; `hint` how to write one).
    struct LinkInertiaImpossible { link: String, why: String, hint: &'static str, span: Span }
        = error(ROBOT_IMPORT)
        message("link `{link}`: the inertia is impossible: {why}")
        label(span, "not a body's inertia")
        help("{hint}");

    /// A moving joint's axis of length zero.
    struct AxisIsZero { joint: String, span: Span }
        = error(ROBOT_IMPORT)
        message("joint `{joint}`: the axis is zero")
        label(span, "no direction");

    /// A revolute or prismatic joint (`kind`) without `<limit>`.
    struct NoLimit { joint: String, kind: &'static str, span: Span }
        = error(ROBOT_IMPORT)
        message("joint `{joint}`: a {kind} joint needs a `<limit>`")
        label(span, "no `<limit>`")
        help("add `<limit lower=\"..\" upper=\"..\" effort=\"..\" velocity=\"..\"/>`, or make a \
              turning joint without limits `continuous`");

    /// A `<limit>` whose lower limit is above its upper.
    struct LimitsReversed { joint: String, lower: f64, upper: f64, span: Span }
        = error(ROBOT_IMPORT)
        message("joint `{joint}`: the lower limit {lower} is above the upper {upper}")
        label(span, "empty range");

    /// A negative `<dynamics damping>`.
    struct NegativeDamping { joint: String, span: Span }
        = error(ROBOT_IMPORT)
        message("joint `{joint}`: the damping must be >= 0")
        label(span, "negative");

    /// A link's or joint's (`what`) name that is no EventGraph name; `suggestion` is one.
    struct NotAName { what: &'static str, name: String, suggestion: String, span: Span }
        = error(ROBOT_IMPORT)
        message("{what} `{name}` is not a name in EventGraph")
        label(span, "not a name")
        help("state names are made of it; rename it, e.g. `{suggestion}` (letters, digits and \
              `_`, not starting with a digit, not a keyword)");

    /// A link's or joint's (`what`) name that whole-body state names take.
    struct ReservedUrdfName { what: &'static str, name: String, span: Span }
        = error(ROBOT_IMPORT)
        message("`{name}` cannot name a link or a joint")
        label(span, "a reserved name")
        help("`{name}.…` reads the whole robot or the world; rename it, e.g. `{name}_{what}`");
}
