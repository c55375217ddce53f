-- plm session records in PostgreSQL, schema version 1 (of this engine): the
-- tables of the lab's SQLite files at their version 4, in one database for
-- every session of a study. Columns keep the lab's names, types and meanings
-- (schema/migrations/001_initial.sql to 004_stimulus_size_and_checks.sql give
-- the units: times in seconds on the session clock, wall-clock stamps ISO 8601
-- UTC as text); each row carries its session's uuid. Events and check rows get
-- an id, which orders them as SQLite's rowid does.

CREATE TABLE session (
  uuid               TEXT PRIMARY KEY,
  -- One online session per participant, as one file per participant in a folder.
  participant        TEXT NOT NULL UNIQUE,
  demographics       TEXT,
  started_at         TEXT NOT NULL,
  ended_at           TEXT,
  status             TEXT NOT NULL CHECK (status IN ('running', 'completed', 'aborted', 'crashed')),
  seed               BIGINT NOT NULL,
  design             TEXT NOT NULL,
  config             TEXT NOT NULL,
  mode               TEXT NOT NULL,
  observer           TEXT,
  software_version   TEXT NOT NULL,
  gl_vendor          TEXT,
  gl_renderer        TEXT,
  screen_width       INTEGER,
  screen_height      INTEGER,
  refresh_hz         DOUBLE PRECISION,
  stimulus_set_name  TEXT NOT NULL,
  stimulus_set_hash  TEXT NOT NULL,
  walkers            TEXT NOT NULL,
  participant_index  INTEGER CHECK (participant_index >= 0),
  counterbalancing   TEXT,
  study_seed         BIGINT,
  plan_seed          BIGINT,
  position_rotation  INTEGER CHECK (position_rotation BETWEEN 0 AND 3),
  stimulus_size      TEXT
);

CREATE TABLE plan (
  session_uuid   TEXT NOT NULL REFERENCES session(uuid),
  slot           INTEGER NOT NULL,
  practice       INTEGER NOT NULL CHECK (practice IN (0, 1)),
  top_left       TEXT NOT NULL,
  top_right      TEXT NOT NULL,
  bottom_left    TEXT NOT NULL,
  bottom_right   TEXT NOT NULL,
  phase_top_left     DOUBLE PRECISION NOT NULL,
  phase_top_right    DOUBLE PRECISION NOT NULL,
  phase_bottom_left  DOUBLE PRECISION NOT NULL,
  phase_bottom_right DOUBLE PRECISION NOT NULL,
  PRIMARY KEY (session_uuid, practice, slot)
);

CREATE TABLE attempt (
  session_uuid   TEXT NOT NULL REFERENCES session(uuid),
  practice       INTEGER NOT NULL CHECK (practice IN (0, 1)),
  trial          INTEGER NOT NULL,
  attempt        INTEGER NOT NULL,
  slot           INTEGER NOT NULL,
  top_left       TEXT NOT NULL,
  top_right      TEXT NOT NULL,
  bottom_left    TEXT NOT NULL,
  bottom_right   TEXT NOT NULL,
  phase_top_left     DOUBLE PRECISION NOT NULL,
  phase_top_right    DOUBLE PRECISION NOT NULL,
  phase_bottom_left  DOUBLE PRECISION NOT NULL,
  phase_bottom_right DOUBLE PRECISION NOT NULL,
  outcome        TEXT NOT NULL CHECK (outcome IN ('answered', 'timeout', 'aborted')),
  chosen_1       TEXT,
  chosen_2       TEXT,
  onset_s        DOUBLE PRECISION,
  first_click_s  DOUBLE PRECISION,
  second_click_s DOUBLE PRECISION,
  input_method   TEXT,
  frames_drawn   INTEGER NOT NULL DEFAULT 0,
  frames_dropped INTEGER NOT NULL DEFAULT 0,
  longest_frame_s DOUBLE PRECISION,
  ended_at       TEXT NOT NULL,
  responder      TEXT CHECK (responder IN ('person', 'simulated', 'replay')),
  PRIMARY KEY (session_uuid, practice, trial, attempt),
  CHECK ((outcome = 'answered') = (chosen_1 IS NOT NULL AND chosen_2 IS NOT NULL))
);

CREATE TABLE event (
  id           BIGSERIAL PRIMARY KEY,
  session_uuid TEXT NOT NULL REFERENCES session(uuid),
  t_s          DOUBLE PRECISION NOT NULL,
  at           TEXT NOT NULL,
  kind         TEXT NOT NULL,
  detail       TEXT
);
CREATE INDEX event_by_session ON event (session_uuid, id);

CREATE TABLE session_check (
  id           BIGSERIAL PRIMARY KEY,
  session_uuid TEXT NOT NULL REFERENCES session(uuid),
  at           TEXT NOT NULL,
  name         TEXT NOT NULL,
  measured     TEXT NOT NULL,
  value        DOUBLE PRECISION,
  unit         TEXT,
  threshold    TEXT,
  result       TEXT NOT NULL CHECK (result IN ('pass', 'fail', 'n/a'))
);
CREATE INDEX session_check_by_session ON session_check (session_uuid, id);
