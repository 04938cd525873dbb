//! Where a flight's room comes from (`--room`, `--seed`, or neither): a
//! room file, a room generated from a seed, or the built-in room of
//! `groundseg demo` (fixtures/flight/demo-room.toml, compiled in), each
//! with the seed of its textures and sensor noise.

use super::room::Room;
use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// The built-in room of `groundseg demo` (fixtures/flight/demo-room.toml).
pub const DEMO_ROOM: &str = include_str!("../../fixtures/flight/demo-room.toml");
/// The texture seed of the built-in room and of room files.
pub const DEMO_SEED: u64 = 2016;

/// Where the room comes from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RoomSource {
    /// The built-in room, textures seeded by `DEMO_SEED`.
    BuiltIn,
    /// A room file, textures seeded by `DEMO_SEED`.
    File(PathBuf),
    /// A room generated from the seed, which also seeds its textures.
    Seed(u64),
}

impl RoomSource {
    /// The source of a `--room FILE` and a `--seed N`: the file if there is
    /// one, else the seed, else the built-in room.
    pub fn new(file: Option<&Path>, seed: Option<u64>) -> RoomSource {
        match (file, seed) {
            (Some(p), _) => RoomSource::File(p.to_path_buf()),
            (None, Some(s)) => RoomSource::Seed(s),
            (None, None) => RoomSource::BuiltIn,
        }
    }

    /// The room and its texture seed; a room file's errors name the file.
    pub fn load(&self) -> Result<(Room, u64)> {
        Ok(match self {
            RoomSource::File(p) => (Room::load(p)?, DEMO_SEED),
            RoomSource::Seed(s) => (Room::from_seed(*s), *s),
            RoomSource::BuiltIn => {
                let room: Room =
                    toml::from_str(DEMO_ROOM).map_err(|e| Error::param("room", e.to_string()))?;
                (room, DEMO_SEED)
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_wins_over_a_seed_and_neither_is_the_built_in_room() {
        let file = Path::new("r.toml");
        assert_eq!(
            RoomSource::new(Some(file), Some(3)),
            RoomSource::File(file.into())
        );
        assert_eq!(RoomSource::new(None, Some(3)), RoomSource::Seed(3));
        assert_eq!(RoomSource::new(None, None), RoomSource::BuiltIn);
    }

    #[test]
    fn each_source_gives_its_room_and_texture_seed() {
        let (built_in, seed) = RoomSource::BuiltIn.load().unwrap();
        assert_eq!(seed, DEMO_SEED);
        assert_eq!(built_in.size, [7.0, 12.0, 2.8]);
        assert!(built_in.validate().is_ok());
        let (generated, seed) = RoomSource::Seed(7).load().unwrap();
        assert_eq!(seed, 7);
        assert_eq!(generated, Room::from_seed(7));
        let dir =
            std::env::temp_dir().join(format!("groundseg-room-source-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("room.toml");
        std::fs::write(&path, DEMO_ROOM).unwrap();
        let (from_file, seed) = RoomSource::File(path.clone()).load().unwrap();
        assert_eq!((from_file, seed), (built_in, DEMO_SEED));
        std::fs::write(&path, "size = 3\n").unwrap();
        let e = RoomSource::File(path.clone())
            .load()
            .unwrap_err()
            .to_string();
        assert!(e.contains("room.toml"), "{e}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
