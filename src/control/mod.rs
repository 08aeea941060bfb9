//! The per-tick controller plugin and the controllers (§7.3, §7.6).
