//! The settings of the worlds alone — the physics world with its rasterisation, and the rover's sensor
//! — as the commands that run a saved policy or a planner read them: the `[physics]` and `[sensing]`
//! sections of any configuration file (a run's `config.toml` holds them beside the learner's, which are
//! left alone), and `--set` of their own keys.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Error, io_error};
use crate::settings::{merge, migrate, set_keys};
use crate::world::physics::PhysicsConfig;
use crate::world::sensing::SensingConfig;
use crate::world::terrain::CELL_SIZE_M;

/// The worlds' settings.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WorldSettings {
    /// The physics world and the rasterisation of continuous fields (in either world).
    pub physics: PhysicsConfig,
    /// The rover's sensor (a planner's; a saved policy senses as it was trained to).
    pub sensing: SensingConfig,
}

/// The sections of a configuration file that [`WorldSettings`] reads.
const SECTIONS: [&str; 2] = ["physics", "sensing"];

impl WorldSettings {
    /// The sections it reads of the TOML `text` (`source` names it in errors), over the defaults; keys
    /// of earlier releases are read where they live now.
    pub fn from_toml(text: &str, source: &str) -> Result<Self, Error> {
        let migrated = migrate(text);
        let text = migrated.as_deref().unwrap_or(text);
        let mut table: toml::Table = toml::from_str(text).map_err(|e| Error::Config(format!("{source}: {e}")))?;
        table.retain(|k, _| SECTIONS.contains(&(k as &str)));
        let mut root = toml::Value::try_from(Self::default()).expect("settings serialise");
        merge(&mut root, toml::Value::Table(table));
        let settings: Self =
            root.try_into().map_err(|e: toml::de::Error| Error::Config(format!("{source}: {}", e.message())))?;
        Ok(settings)
    }

    /// Reads them from a configuration file.
    pub fn from_file(path: &Path) -> Result<Self, Error> {
        let text = std::fs::read_to_string(path).map_err(|e| io_error(path, e))?;
        Self::from_toml(&text, &path.display().to_string())
    }

    /// The settings with the `KEY=VALUE` assignments applied (keys of its own sections), checked.
    pub fn with_sets(&self, assignments: &[String]) -> Result<Self, Error> {
        let s: Self = set_keys(self, assignments)?;
        s.validate()?;
        Ok(s)
    }

    /// Checks ranges; the error names the setting.
    pub fn validate(&self) -> Result<(), Error> {
        self.physics.validate(CELL_SIZE_M)?;
        self.sensing.validate()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_worlds_sections_are_read() {
        let text = "[dqn]\ngamma = 0.5\n[physics.raster]\nmargin = 0.2\n[sensing]\nrange = 3.0\nturned_replay = true\n";
        let w = WorldSettings::from_toml(text, "c.toml").unwrap();
        assert_eq!((w.physics.raster.margin, w.sensing.range), (0.2, 3.0));
        let w = w.with_sets(&["physics.raster.margin=0".into(), "sensing.window=3".into()]).unwrap();
        assert_eq!((w.physics.raster.margin, w.sensing.window), (0.0, 3));
        let e = w.with_sets(&["physics.sensors.fov=-1".into()]).unwrap_err().to_string();
        assert!(e.contains("physics.sensors.fov"), "{e}");
        let e = WorldSettings::from_toml("[physics]\nnope = 1\n", "c.toml").unwrap_err().to_string();
        assert!(e.contains("c.toml") && e.contains("nope"), "{e}");
    }
}
