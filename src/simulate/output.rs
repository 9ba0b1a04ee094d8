//! Output files (filled below).
