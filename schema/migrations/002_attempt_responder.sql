-- plm session database, schema version 2: who answered each attempt.
-- A session can be resumed by another responder (a person's session continued
-- by a simulated observer); analysis must be able to tell the attempts apart.

ALTER TABLE attempt ADD COLUMN responder TEXT  -- 'person', 'simulated' or 'replay'
  CHECK (responder IN ('person', 'simulated', 'replay'));

-- Older attempts: a replay session's are replayed; a simulated click, or a
-- session with an observer, is simulated; the rest were a person's.
UPDATE attempt SET responder = (
  SELECT CASE
           WHEN s.mode = 'replay' THEN 'replay'
           WHEN attempt.input_method = 'simulated' OR s.observer IS NOT NULL THEN 'simulated'
           ELSE 'person'
         END
  FROM session AS s WHERE s.uuid = attempt.session_uuid);
