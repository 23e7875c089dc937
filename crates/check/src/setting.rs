//! Stage 1, the setting: the file's robots and its world block, settled before any node
//! is declared, as every later stage reads the world's state names and its `g`.

use std::path::{Path, PathBuf};

use egc_diag::Diagnostic;
use egc_sim::names::Names;
use egc_sim::{Variation, World};
use egc_syntax::ast::{self, Item};

use super::expr::Lowerer;
use super::{Files, ImportedFile, declare, lexical, mujoco, robot, world};

/// Where the imports of a file are read from, and by what (the CLI's disk, or the
/// language server's store of unchanged files).
pub(crate) struct Reader<'a> {
    /// The importing file's directory (`None`: the current one).
    pub dir: Option<&'a Path>,
    pub files: &'a dyn Files,
}

impl Reader<'_> {
    /// The path of an import written `path`, as messages show it. `..` is taken away
    /// lexically: the importing file's directory need not exist yet (an experiment's
    /// copy is checked before its directory is made).
    pub fn full(&self, path: &str) -> PathBuf {
        match self.dir {
            Some(dir) => lexical(&dir.join(path)),
            None => PathBuf::from(path),
        }
    }
}

/// The world the graph runs in: what names the state and the ports' joints in every
/// later stage, and what the program carries to the simulator.
pub(crate) struct Setting {
    pub world: World,
    /// The spreads of the world block: the worlds learning scores on.
    pub variation: Variation,
    /// The state names of the world's robot.
    pub names: Names,
    /// The files read on the way (URDF files, a MuJoCo model), with their problems.
    pub imports: Vec<ImportedFile>,
}

/// The robots the file declares and the world block: every `robot` statement is lowered
/// (the world block selects one by its name), then the world.
pub(crate) fn settle(file: &ast::File, reader: &Reader, sink: &mut Vec<Diagnostic>) -> Setting {
    let mut imports = Vec::new();
    let mut robots: Vec<world::DeclaredRobot> = Vec::new();
    let mut worlds = Vec::new();
    for item in &file.items {
        match item {
            Item::World(w) => worlds.push(w),
            Item::Robot(r) => declare_robot(r, reader, &mut robots, &mut imports, sink),
            _ => {}
        }
    }
    let (world, names, variation) = match worlds.first().and_then(|w| Some((*w, w.model.as_ref()?)))
    {
        Some((block, path)) => {
            world::duplicate_worlds(&worlds, sink);
            let (world, names) = mujoco::mujoco_world(block, path, reader, &mut imports, sink);
            (world, names, Variation::default())
        }
        None => world::lower_world(&worlds, &robots, sink),
    };
    Setting {
        world,
        variation,
        names,
        imports,
    }
}

/// A `robot` statement, lowered into `robots` unless its name is taken.
fn declare_robot(
    r: &ast::RobotDecl,
    reader: &Reader,
    robots: &mut Vec<world::DeclaredRobot>,
    imports: &mut Vec<ImportedFile>,
    sink: &mut Vec<Diagnostic>,
) {
    if let Some(first) = robots.iter().find(|d| d.name.name == r.name.name) {
        declare::duplicate(&r.name, first.name.span, "robot", sink);
        return;
    }
    let robot = match &r.body {
        ast::RobotBody::Block(entries) => {
            // The world is not known yet: a robot block's values are read in the
            // default one, with no state names.
            let mut unused = Vec::new();
            let names = Names::default();
            let mut lw = Lowerer::new(sink, &mut unused, World::default().gravity, &names);
            robot::lower_block(&r.name, entries, &mut lw).map(|robot| (robot, [0.0; 3]))
        }
        ast::RobotBody::Import(path) => robot::import_robot(&r.name, path, reader, imports, sink),
    };
    let (robot, base_position) = match robot {
        Some((robot, at)) => (Some(robot), at),
        None => (None, [0.0; 3]),
    };
    robots.push(world::DeclaredRobot {
        name: r.name.clone(),
        robot,
        base_position,
    });
}
