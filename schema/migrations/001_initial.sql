-- plm session database, schema version 1.
-- One file per session. Times are seconds (SI) on the session's monotonic
-- clock unless a column name says otherwise; wall-clock stamps are ISO 8601 UTC.

CREATE TABLE session (
  uuid               TEXT PRIMARY KEY,
  participant        TEXT NOT NULL,
  demographics       TEXT,              -- JSON object, optional
  started_at         TEXT NOT NULL,     -- ISO 8601 UTC
  ended_at           TEXT,              -- ISO 8601 UTC, set when the session ends
  status             TEXT NOT NULL CHECK (status IN ('running', 'completed', 'aborted', 'crashed')),
  seed               INTEGER NOT NULL,
  design             TEXT NOT NULL,     -- 'random' or 'balanced'
  config             TEXT NOT NULL,     -- the study configuration, JSON
  mode               TEXT NOT NULL,     -- 'window', 'headless' or 'replay'
  observer           TEXT,              -- simulated observer JSON; NULL for a person
  software_version   TEXT NOT NULL,
  gl_vendor          TEXT,
  gl_renderer        TEXT,
  screen_width       INTEGER,
  screen_height      INTEGER,
  refresh_hz         REAL,              -- measured at start
  stimulus_set_name  TEXT NOT NULL,
  stimulus_set_hash  TEXT NOT NULL,
  walkers            TEXT NOT NULL      -- JSON array of walker metadata (id, label, period, ...)
);

-- The whole trial plan, drawn from the seed at session start: screens in the
-- order they are shown; a timeout moves on to the next slot of the same kind.
CREATE TABLE plan (
  session_uuid   TEXT NOT NULL REFERENCES session(uuid),
  slot           INTEGER NOT NULL,      -- 0-based order within its kind
  practice       INTEGER NOT NULL CHECK (practice IN (0, 1)),
  top_left       TEXT NOT NULL,
  top_right      TEXT NOT NULL,
  bottom_left    TEXT NOT NULL,
  bottom_right   TEXT NOT NULL,
  phase_top_left     REAL NOT NULL,     -- start phase, fraction of a gait cycle in [0, 1)
  phase_top_right    REAL NOT NULL,
  phase_bottom_left  REAL NOT NULL,
  phase_bottom_right REAL NOT NULL,
  PRIMARY KEY (session_uuid, practice, slot)
);

-- Every attempt at a trial, committed in its own transaction when it ends.
CREATE TABLE attempt (
  session_uuid   TEXT NOT NULL REFERENCES session(uuid),
  practice       INTEGER NOT NULL CHECK (practice IN (0, 1)),
  trial          INTEGER NOT NULL,      -- 1-based; answered trials count to the study's total
  attempt        INTEGER NOT NULL,      -- 1-based within the trial; > 1 after timeouts
  slot           INTEGER NOT NULL,      -- plan slot shown
  top_left       TEXT NOT NULL,
  top_right      TEXT NOT NULL,
  bottom_left    TEXT NOT NULL,
  bottom_right   TEXT NOT NULL,
  phase_top_left     REAL NOT NULL,
  phase_top_right    REAL NOT NULL,
  phase_bottom_left  REAL NOT NULL,
  phase_bottom_right REAL NOT NULL,
  outcome        TEXT NOT NULL CHECK (outcome IN ('answered', 'timeout', 'aborted')),
  chosen_1       TEXT,                  -- walker id of the first selected walker (answered only)
  chosen_2       TEXT,                  -- walker id of the second selected walker (answered only)
  onset_s        REAL,                  -- stimulus onset: right after the first frame's buffer swap
  first_click_s  REAL,                  -- from onset
  second_click_s REAL,                  -- from onset; the response time of an answered trial
  input_method   TEXT,                  -- 'mouse', 'keyboard' or 'simulated'
  frames_drawn   INTEGER NOT NULL DEFAULT 0,
  frames_dropped INTEGER NOT NULL DEFAULT 0,
  longest_frame_s REAL,
  ended_at       TEXT NOT NULL,         -- ISO 8601 UTC
  PRIMARY KEY (session_uuid, practice, trial, attempt),
  CHECK ((outcome = 'answered') = (chosen_1 IS NOT NULL AND chosen_2 IS NOT NULL))
);

-- Things that happen outside trials: focus lost or regained, pause, resume,
-- refresh-rate warnings, crash recovery.
CREATE TABLE event (
  session_uuid TEXT NOT NULL REFERENCES session(uuid),
  t_s          REAL NOT NULL,           -- session clock
  at           TEXT NOT NULL,           -- ISO 8601 UTC
  kind         TEXT NOT NULL,
  detail       TEXT
);
