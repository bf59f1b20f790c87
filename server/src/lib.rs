//! HTTP API of deckvib. Being written.
