SELECT (SELECT COUNT(*) FROM specs)          AS specs,
       (SELECT COUNT(*) FROM spec_revisions) AS spec_revisions,
       (SELECT COUNT(*) FROM jobs)           AS jobs,
       (SELECT COUNT(*) FROM reports)        AS reports,
       (SELECT COUNT(*) FROM job_events)     AS job_events
