//! A `world` block's problems: its name, its keys, its values.

use crate::Span;

crate::problems! {
    /// A world that is neither built in nor a robot of the file.
    struct UnknownWorld { name: String, span: Span, suggestion: String }
        = error(UNKNOWN_WORLD)
        message("unknown world `{name}`")
        label(span, "not a built-in world")
        help("{suggestion}");

    /// A key no setting of the world has; what is said depends on how near it is to
    /// one (an unknown joint, a link that has no start position, ...), so the checker's
    /// one function that tells them apart gives the sentences.
    struct UnknownWorldSetting { message: String, help: String, span: Span }
        = error(UNKNOWN_WORLD_KEY)
        message("{message}")
        label(span, "unknown setting")
        help("{help}");

    /// A key no setting of a MuJoCo world has.
    struct UnknownMujocoSetting { key: String, span: Span, suggestion: String }
        = error(UNKNOWN_WORLD_KEY)
        message("unknown setting `{key}` for a MuJoCo world")
        label(span, "unknown setting")
        help("{suggestion}");

    /// A number outside what its setting takes: `need` as `Need::text` says it.
    struct WrongNumber { key: String, need: &'static str, value: String, span: Span }
        = error(BAD_WORLD_VALUE)
        message("`{key}` must be {need}, not {value}")
        label(span, "bad value")
        help("see the world's settings in the language reference");

    /// A range where a setting takes a number.
    struct NumberNotRange { key: String, span: Span }
        = error(BAD_WORLD_VALUE)
        message("`{key}` takes a number, not a range")
        label(span, "bad value")
        help("write a single number");

    /// `off` on a setting other than `trampoline`.
    struct CannotBeOff { key: String, span: Span, hint: &'static str }
        = error(BAD_WORLD_VALUE)
        message("`{key}` cannot be `off`")
        label(span, "bad value")
        help("{hint}");

    /// A range `[lo, hi]` that is empty or not finite.
    struct BadWorldRange { key: String, lo: f64, hi: f64, span: Span }
        = error(BAD_WORLD_VALUE)
        message("`{key}` must be `[lo, hi]` with lo <= hi, not [{lo}, {hi}]")
        label(span, "bad value")
        help("write the lower bound first");

    /// A number where a setting takes a range.
    struct RangeNotNumber { key: String, span: Span }
        = error(BAD_WORLD_VALUE)
        message("`{key}` takes a range")
        label(span, "bad value")
        help("write `[lo, hi]` in radians");

    /// A value that is none of a setting's words (`say` names them); `written` is the
    /// word written, if one was, and `suggestion` the words near it.
    struct NotAWord {
        key: String,
        say: String,
        written: Option<String>,
        suggestion: Option<String>,
        span: Span,
    }
        = error(BAD_WORLD_VALUE)
        message("{}", match &written {
            Some(w) => format!("`{key}` is {say}, not `{w}`"),
            None => format!("`{key}` is {say}"),
        })
        label(span, "bad value")
        help("{}", suggestion.unwrap_or_else(|| format!("write {say}")));

    /// A number that must be whole and within [lo, hi].
    struct NotWhole { key: String, lo: f64, hi: f64, value: f64, span: Span }
        = error(BAD_WORLD_VALUE)
        message("`{key}` must be a whole number in [{lo}, {hi}], not {value}")
        label(span, "bad value")
        help("write a whole number");

    /// `dt` and `duration` that make no steps, or too many (`why` is the simulator's).
    struct BadStepCount { why: String, span: Span, hint: &'static str }
        = error(BAD_WORLD_VALUE)
        message("{why}")
        label(span, "here")
        help("{hint}");

    /// A `floor.*` or `trampoline.*` key (of `owner`) where the robot meets `ground`.
    struct StrayGroundKey { key: String, owner: String, ground: &'static str, span: Span }
        = error(BAD_WORLD_VALUE)
        message("`{key}` sets the {owner}, and this world's robot meets {ground}")
        label(span, "changes nothing here")
        help("remove it, or set `ground = {owner};` to run the robot on the {owner}");

    /// A floating robot that nothing places, inside the ground: `z0` is its root's
    /// start height key, `raise_to` enough of it, `at` where the root starts.
    struct StartsInGround { how_far: String, span: Span, z0: String, raise_to: String, at: String }
        = error(BAD_WORLD_VALUE)
        message("the robot starts {how_far} below the ground's surface")
        label(span, "nothing raises it")
        help("set `{z0} = {raise_to};` (or more) in this block: the root link's frame starts at z = {at} and the robot would be flung out of the ground");

    /// A `drop_height` or root `z0` that puts the robot inside the ground.
    struct PlacedInGround { key: String, how_far: String, span: Span }
        = error(BAD_WORLD_VALUE)
        message("with this `{key}` the robot starts {how_far} below the ground's surface")
        label(span, "the robot starts inside the ground")
        help("{}", if key == "drop_height" {
            format!("raise `{key}` by at least {how_far}: `drop_height` is the height of the robot's top above the surface, and a robot that starts inside the ground is flung out of it")
        } else {
            format!("raise `{key}` by at least {how_far}: `{key}` is the height of the root link's frame, and a robot that starts inside the ground is flung out of it")
        });

    /// A MuJoCo world with both `steps` and `duration`.
    struct StepsAndDuration { span: Span }
        = error(BAD_WORLD_VALUE)
        message("`steps` and `duration` both set the time limit")
        label(span, "set again here")
        help("keep one of them");

    /// A spread on a MuJoCo world's setting.
    struct MujocoSpread { key: String, span: Span }
        = error(BAD_SPREAD)
        message("`{key}` of a MuJoCo world cannot vary")
        label(span, "a spread")
        help("a MuJoCo world's start is varied by `reset_noise`; remove the spread");

    /// A second `world` block.
    struct DuplicateWorld { span: Span, first: Span }
        = error(DUPLICATE_WORLD)
        message("more than one `world` block")
        label(span, "second world")
        secondary(first, "first world")
        help("a file runs in one world; merge the settings into the first block");

    /// A value of the hopper's `trampoline` other than `off`; `range` when it is a
    /// range (which cannot be followed by the trampoline's own settings).
    struct TrampolineTakesOff { span: Span, range: bool }
        = error(BAD_WORLD_VALUE)
        message("`trampoline` takes `off`")
        label(span, "bad value")
        help("write `trampoline = off;` for free flight{}",
            if range { "" } else { ", or set `trampoline.stiffness` and the like" });

    /// `base = floating` for a robot whose URDF root has no mass.
    struct MasslessRootFloats { root: String, span: Span }
        = error(BAD_WORLD_VALUE)
        message("the root link `{root}` has no mass: the robot cannot float")
        label(span, "bad value")
        help("its URDF file gives the root no `<inertial>`, which makes a fixed base; give it one for a robot that flies");

    /// A MuJoCo world in an egc built without MuJoCo.
    struct NoMujoco { world: String, span: Span }
        = error(NO_MUJOCO)
        message("world `{world}` is a MuJoCo model, and this egc is built without MuJoCo")
        label(span, "an MJCF model")
        help("build egc with MuJoCo: run `scripts/mujoco-setup.sh`, then build with the environment it prints and `--features mujoco` (README, \"MuJoCo\")");

    /// A MuJoCo model that cannot be read; the label says why.
    struct CannotReadModel { path: String, why: String, span: Span }
        = error(ROBOT_IMPORT)
        message("cannot read MuJoCo model `{path}`")
        label(span, "{why}")
        help("the path is relative to the directory of this file");

    /// A port on a joint no motor of the model drives; `help` names the driven ones.
    struct UnactuatedJoint { joint: String, span: Span, help: String }
        = error(UNACTUATED_JOINT)
        message("no motor of the model drives joint `{joint}`")
        label(span, "no actuator on this joint")
        help("{help}");
}
