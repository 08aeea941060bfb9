//! The SPARK basic behaviours: optomotor, potential-field avoidance, phonotaxis (§7.6.1).
