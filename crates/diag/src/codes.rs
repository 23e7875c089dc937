//! Every diagnostic code, with a one-line title (`docs/diagnostics.md` explains each).
//!
//! EG001..EG008 are the eight constraints of the thesis' appendix B (fixed); EG1xx are
//! syntax, name, type and value errors; EG2xx are warnings: all found by the checker.
//! While a graph runs, the dispatcher reports EG003 and EG007 again, and EX001..EX006,
//! which only execution can find.

/// Who finds the problems of a code.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// `egc check`, before anything runs (the dispatcher may report some again).
    Check,
    /// The dispatcher or the episode, while a graph runs.
    Run,
}

/// One diagnostic code.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Code {
    pub code: &'static str,
    pub title: &'static str,
    pub stage: Stage,
}

macro_rules! codes {
    ($($stage:ident { $($name:ident = $code:literal, $title:literal;)* })*) => {
        $($(#[doc = $title] pub const $name: &str = $code;)*)*
        /// Every code, with its title and who finds it, in code order.
        pub const ALL: &[Code] = &[
            $($(Code { code: $code, title: $title, stage: Stage::$stage },)*)*
        ];
    };
}

codes! {
  Check {
    UNREACHABLE_NODE = "EG001", "a node is not reachable from the start node";
    END_UNREACHABLE = "EG002", "the end node is not reachable through events and event edges";
    EE_METRIC_NOT_POSITIVE = "EG003", "an event edge's metric is not positive, or a lead hangs on an unpredicted event";
    LEAD_READS_STATE = "EG004", "a negative metric reads the state";
    EDGE_INTO_EVENT = "EG005", "an event is the to-point of an edge from a control point";
    TWO_INCOMING_EDGES = "EG006", "a point is the to-point of two edges";
    BEFORE_PREVIOUS_EVENT = "EG007", "a point can be placed before the previous event of its event";
    SIGN_NOT_FIXED = "EG008", "a metric's sign is not known when execution starts";

    SYNTAX = "EG100", "syntax error";
    UNKNOWN_NODE = "EG101", "unknown node";
    DUPLICATE_NAME = "EG102", "a name is declared twice";
    UNKNOWN_POINT = "EG103", "a primitive has no such point";
    POINT_FORM = "EG104", "an event named with a point, or a control node without one";
    UNKNOWN_PRIMITIVE = "EG105", "unknown primitive";
    MISSING_ARGUMENT = "EG106", "a primitive argument is missing";
    UNKNOWN_ARGUMENT = "EG107", "a primitive has no such argument";
    DUPLICATE_ARGUMENT = "EG108", "a primitive argument is given twice";
    UNKNOWN_NAME = "EG109", "unknown name in an expression";
    TYPE_MISMATCH = "EG110", "an expression has the wrong type";
    UNKNOWN_FUNCTION = "EG111", "unknown function";
    ARITY = "EG112", "a function is called with the wrong number of arguments";
    EMPTY_LEARN_RANGE = "EG113", "a `learn` range is empty";
    LEARN_INIT_OUTSIDE = "EG114", "a `learn` initial value is outside its range";
    NOT_CONSTANT = "EG115", "a value that must be constant reads the state or a parameter";
    LEARN_NOT_ALLOWED = "EG116", "`learn` where no parameter may stand";
    UNKNOWN_WORLD = "EG117", "unknown world";
    UNKNOWN_WORLD_KEY = "EG118", "unknown world setting";
    BAD_WORLD_VALUE = "EG119", "a world setting has a bad value";
    DUPLICATE_KEY = "EG120", "a setting is given twice";
    UNKNOWN_PORT = "EG121", "a control node writes an unknown port";
    UNKNOWN_JOINT = "EG122", "a port drives an unknown joint";
    JOINT_TWO_PORTS = "EG123", "two ports drive one joint";
    PREDICT_NOT_EE = "EG124", "`predict` on an edge that is not an event edge";
    MISSING_START_END = "EG125", "no start node or no end node";
    DUPLICATE_START_END = "EG126", "more than one start node or end node";
    BAD_OBJECTIVE_EVENT = "EG127", "`maximize at` names no event";
    DUPLICATE_MAXIMIZE = "EG128", "more than one `maximize`";
    UNKNOWN_LEARN_KEY = "EG129", "unknown learning setting";
    BAD_LEARN_VALUE = "EG130", "a learning setting has a bad value";
    SELF_EDGE = "EG131", "an edge from a point to itself";
    CYCLE = "EG132", "the points' times depend on each other in a cycle";
    WIDTH_NOT_POSITIVE = "EG133", "a primitive width can be zero or negative";
    DUPLICATE_WORLD = "EG134", "more than one `world` block";
    BAD_CONTACT_ARGUMENT = "EG135", "`contact` takes a link";
    EDGE_INTO_START = "EG136", "the start node is the to-point of an edge";
    DUPLICATE_LEARN_BLOCK = "EG137", "more than one `learn` block";
    INFINITE_LEARN_RANGE = "EG138", "a `learn` range is not finite";
    UNKNOWN_ROBOT_PROPERTY = "EG139", "a link, joint or robot has no such property";
    BAD_ROBOT_VALUE = "EG140", "a robot property has a bad value";
    ROBOT_NOT_TREE = "EG141", "a robot's links and joints do not form a tree";
    ROBOT_IMPORT = "EG142", "a robot file cannot be read";
    ZENO_LOOP = "EG150", "a loop can run a lap in no time";
    NOT_A_LOOP = "EG151", "a `repeat` edge does not lead back to an earlier event";
    LOOP_WITHOUT_EXIT = "EG152", "a loop does not say when it ends";
    NESTED_LOOP = "EG153", "a loop inside another loop's lap";
    BAD_HOLD_OFF = "EG154", "an `after` hold-off on an edge that is not an event edge, or one that can be negative";
    BAD_SAMPLE = "EG155", "a sampled value `X@E` or a `count(E)` names no event or no state name";
    DUPLICATE_STOP = "EG156", "more than one `stop` rule";
    BAD_SPREAD = "EG157", "a world setting cannot vary, or its spread is bad";
    NO_MUJOCO = "EG170", "a world names a MuJoCo model, and this egc is built without MuJoCo";
    UNACTUATED_JOINT = "EG171", "a port drives a joint that no motor of the MuJoCo model drives";

    UNUSED_PORT = "EG200", "a port is not written by any control node";
    NEVER_ACTIVE = "EG201", "a control node cannot become active before the time limit";
    BEFORE_UNPREDICTED_EVENT = "EG202", "a point can be placed before the unpredicted event it hangs from";
    ROBOT_IMPORT_PARTIAL = "EG203", "part of a robot file is not simulated";
    START_OUTSIDE_RANGE = "EG204", "a joint starts outside its range";
    LOOKS_LIKE_DEGREES = "EG205", "a joint's range or initial position is more than a turn: degrees for radians?";
    LONGER_THAN_RUN = "EG206", "a pulse width is longer than the run";
    NOTHING_TO_MAXIMIZE = "EG207", "the file has nothing to maximise";
    NO_TRAMPOLINE_TO_READ = "EG208", "the trampoline's state is read in a world without a trampoline";
    LAP_OVERLAP = "EG210", "two pulses on one port may overlap within a lap";
  }
  Run {
    NAN_METRIC = "EX001", "a metric evaluates to NaN or an infinity";
    NAN_WIDTH = "EX002", "a primitive width evaluates to NaN or an infinity";
    TIMING_CYCLE = "EX003", "re-timing does not settle: the points' times depend on each other in a cycle";
    PARAM_COUNT = "EX004", "the parameter vector does not match the graph's parameters";
    UNANCHORED_NODE = "EX005", "a control node has no point that can be placed on the time axis";
    LIMIT_OVERRUN = "EX006", "a joint is more than a quarter turn past its range";
    NAN_VALUE = "EX007", "a primitive's value (a bell's peak) evaluates to NaN or an infinity";
    NAN_OBJECTIVE = "EX008", "the objective evaluates to NaN or an infinity";
  }
}

/// The run-time codes that are errors, not warnings: the run's result cannot be trusted
/// (`egc simulate` exits 1 on them).
pub const RUN_ERRORS: &[&str] = &[NAN_VALUE, NAN_OBJECTIVE];

/// The title of a code, if it is one.
pub fn title(code: &str) -> Option<&'static str> {
    ALL.iter().find(|c| c.code == code).map(|c| c.title)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_are_unique_and_sorted() {
        for w in ALL.windows(2) {
            assert!(w[0].code < w[1].code, "{} then {}", w[0].code, w[1].code);
        }
    }
}
