-- Per job: how many times it was completed (succeeded events) and how many reports it has.
SELECT j.id AS job_id,
       (SELECT COUNT(*) FROM job_events e WHERE e.job_id = j.id AND e.event = 'succeeded') AS completions,
       (SELECT COUNT(*) FROM reports r WHERE r.job_id = j.id) AS reports
FROM jobs j
ORDER BY j.id
