//! Persistence of deckvib (sqlx). Being written.
