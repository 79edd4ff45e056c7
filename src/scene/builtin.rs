//! Scenes embedded in the binary, so `vitrum render` works with no files.

use super::{Scene, SceneError};

/// A scene shipped inside the binary.
#[derive(Clone, Copy, Debug)]
pub struct BuiltinScene {
    pub name: &'static str,
    pub description: &'static str,
    pub toml: &'static str,
}

/// The built-in scenes; the first is the default.
pub const BUILTIN_SCENES: &[BuiltinScene] = &[
    BuiltinScene {
        name: "glass",
        description: "a hollow drinking glass on a chequered table in front of a wall (default)",
        toml: include_str!("../../scenes/glass.toml"),
    },
    BuiltinScene {
        name: "spheres",
        description: "Whitted-1980 style: mirror, glass and opaque balls on a checker floor",
        toml: include_str!("../../scenes/spheres.toml"),
    },
    BuiltinScene {
        name: "wineglass",
        description: "a smooth mesh wine glass with red wine inside, on the chequered table",
        toml: include_str!("../../scenes/wineglass.toml"),
    },
    BuiltinScene {
        name: "showcase",
        description: "dispersive amber and flint glass on a studio floor in the studio environment, filmic, sRGB",
        toml: include_str!("../../scenes/showcase.toml"),
    },
    BuiltinScene {
        name: "caustics",
        description: "a glass ball, a wine glass and a green tumbler throwing caustics onto a light table",
        toml: include_str!("../../scenes/caustics.toml"),
    },
];

/// Looks a built-in scene up by name.
pub fn builtin(name: &str) -> Option<&'static BuiltinScene> {
    BUILTIN_SCENES.iter().find(|s| s.name == name)
}

impl BuiltinScene {
    /// Parses the embedded TOML (built-ins use no texture or mesh files).
    pub fn load(&self) -> Result<Scene, SceneError> {
        Scene::from_toml_str(self.toml, ".")
    }
}
