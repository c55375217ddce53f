-- plm session database, schema version 4: the stimulus size in degrees of
-- visual angle and the pre-session check (plm-experiment --check), both
-- measured at the start of every windowed session (and again at each resume).

-- JSON object (experiment/visual_angle.h, stimulus_size_json): units
-- ('degrees' or 'pixels'), viewing distance, the physical screen width used and
-- where it came from ('config' or 'monitor'), pixels per degree, the walker
-- height and grid spacing in degrees, centimetres and pixels; with units
-- 'pixels' the reason and the walker height in pixels. NULL headless. A resumed
-- session overwrites it with its new start's values, as the display columns.
ALTER TABLE session ADD COLUMN stimulus_size TEXT;

-- The rows of the pre-session check, measured at each start of the session
-- (docs/plm-experiment.md, "Checking the lab set-up").
CREATE TABLE session_check (
  session_uuid TEXT NOT NULL REFERENCES session(uuid),
  at           TEXT NOT NULL,  -- ISO 8601 UTC of the measurement; one value per start
  name         TEXT NOT NULL,  -- 'refresh_rate', 'disk_space', ...
  measured     TEXT NOT NULL,  -- as --check prints it
  value        REAL,           -- the measured number, in `unit`, where there is one
  unit         TEXT,
  threshold    TEXT,           -- as --check prints it
  result       TEXT NOT NULL CHECK (result IN ('pass', 'fail', 'n/a'))
);
