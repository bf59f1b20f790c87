INSERT INTO reports (job_id, input_hash, body, created_at) VALUES ($1, $2, $3, $4)
