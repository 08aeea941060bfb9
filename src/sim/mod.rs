//! The Rapier2d arena world: arenas, the wheeled rover, its sensors (§7.4, §7.7; SPEC §6–§8).

/// An arena file that does not parse or makes no sense.
#[derive(Debug, thiserror::Error)]
pub enum ArenaError {
    /// Placeholder until the arena schema lands.
    #[error("arena: {0}")]
    Invalid(String),
}
