DELETE FROM spec_shares WHERE spec_id = $1 AND organisation_id = $2
