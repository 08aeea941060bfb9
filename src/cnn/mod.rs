//! RD-CNN
