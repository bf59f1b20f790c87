INSERT INTO job_events (job_id, attempt, event, worker_id, detail, at) VALUES ($1, $2, $3, $4, $5, $6)
