-- Sharing is idempotent: the first share's time stays.
INSERT INTO spec_shares (spec_id, organisation_id, created_at)
VALUES ($1, $2, $3)
ON CONFLICT DO NOTHING
