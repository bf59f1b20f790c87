-- The default catalogue on PostgreSQL: the rows of ../20261215000002_default_catalogue.sql
-- (same ids, bodies and times; a store test checks the two files carry the same rows),
-- with ON CONFLICT DO NOTHING for SQLite's INSERT OR IGNORE.

INSERT INTO specs (id, collection, latest_revision, created_at, updated_at, archived_at)
VALUES
    ('00000000-0000-7000-8000-000000000001', 'vessel',   1, 1797292800000, 1797292800000, NULL),
    ('00000000-0000-7000-8000-000000000101', 'spectrum', 1, 1797292800000, 1797292800000, NULL),
    ('00000000-0000-7000-8000-000000000102', 'spectrum', 1, 1797292800000, 1797292800000, NULL)
ON CONFLICT DO NOTHING;

INSERT INTO spec_revisions (spec_id, revision, body, created_at)
VALUES
    ('00000000-0000-7000-8000-000000000001', 1,
     '{"name": "Shanti Sagar XVI (example)",
       "vessel_type": "cutter_suction_dredger",
       "length_overall_m": 104.0,
       "beam_m": 18.6,
       "depth_m": 5.0,
       "draught_m": 3.5,
       "wave_motion_max_hz": 0.3,
       "sources": [
         {"kind": "cutter", "name": "cutter", "rpm_min": 20.0, "rpm_max": 40.0, "blades": 6,
          "harmonics": 3, "typical": true, "source": "thesis §3.2.3, Table 5",
          "notes": "20-40 rpm, six blades: blade passing 2-4 Hz"},
         {"kind": "pump", "name": "submerged dredge pump", "rpm": 216.0, "blades": 3,
          "harmonics": 3, "typical": true, "source": "thesis §3.2.4, Table 4",
          "notes": "216 rpm, three blades: blade passing 10.8 Hz"},
         {"kind": "pump", "name": "inboard dredge pump", "rpm": 324.0, "blades": 3,
          "harmonics": 3, "typical": true, "source": "thesis §3.2.4, Table 4",
          "notes": "324 rpm, three blades: blade passing 16.2 Hz"},
         {"kind": "motor", "name": "e-motor", "rpm": 1000.0, "orders": [1.0],
          "typical": true, "source": "thesis §3.2.4, Table 4",
          "notes": "about 1000 rpm: 16.7 Hz"},
         {"kind": "engine", "name": "diesel engine", "rpm_min": 600.0, "rpm_max": 1500.0,
          "orders": [1.0], "typical": true, "source": "thesis §3.2.4, Table 5",
          "notes": "near 1000 rpm (Table 4: 16.7 Hz); Table 5 gives the range 10-25 Hz, i.e. 600-1500 rpm"}
       ],
       "spectrum_ids": ["00000000-0000-7000-8000-000000000101",
                        "00000000-0000-7000-8000-000000000102"],
       "notes": "Example vessel of the default catalogue: typical values from the thesis, not measurements. Main particulars from thesis Table 1 (length OA 104 m, width 18.6 m, depth 5 m; cutter power 1500 kW, total power 13000 kW, dredging depth 29 m, suction pipe diameter 0.9 m). The draught is not in Table 1: 3.5 m is an assumed value below the depth. Wave motion below 0.3 Hz: thesis §3.2.2 and Table 5. Sources: the typical CSD inventory of thesis Tables 4-5."}',
     1797292800000),
    ('00000000-0000-7000-8000-000000000101', 1,
     '{"name": "North Sea, moderate (typical)",
       "kind": "jonswap",
       "hs_m": 2.0,
       "tp_s": 9.0,
       "gamma": 3.3,
       "typical": true,
       "source": "thesis §3.2.1 (JONSWAP for the North Sea); Hs and Tp assumed",
       "notes": "Typical values, not a measurement. The thesis characterises the North Sea sea state with the JONSWAP spectrum (Fig. 3-6) but does not state its Hs and Tp; these are assumed values of a moderate sea with the mean JONSWAP peak enhancement 3.3. Its 1 % band (about 0.07-0.28 Hz) lies below the 0.3 Hz of thesis §3.2.2."}',
     1797292800000),
    ('00000000-0000-7000-8000-000000000102', 1,
     '{"name": "North Sea, swell (typical)",
       "kind": "jonswap",
       "hs_m": 1.0,
       "tp_s": 11.0,
       "gamma": 3.3,
       "typical": true,
       "source": "thesis §3.2.1 (JONSWAP for the North Sea); Hs and Tp assumed",
       "notes": "Typical values, not a measurement: an assumed long-period sea, Hs and Tp not from the thesis, mean JONSWAP peak enhancement 3.3."}',
     1797292800000)
ON CONFLICT DO NOTHING;
