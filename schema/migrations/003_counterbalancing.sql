-- plm session database, schema version 3: counterbalancing across participants.
-- A study that counterbalances (study configuration key counterbalancing,
-- plm-experiment --participant-index) derives each participant's plan from the
-- study's seed and the participant's index; the session records how, so that
-- plm-analyze can report the balance a study achieved. All NULL in a session
-- that was not counterbalanced (and in sessions of older files).

-- 0-based index of the participant in the study (the configured participant list or count).
ALTER TABLE session ADD COLUMN participant_index INTEGER CHECK (participant_index >= 0);
-- The scheme, e.g. 'latin_square' (experiment/counterbalance.h).
ALTER TABLE session ADD COLUMN counterbalancing TEXT;
-- The seed every participant's plan of the study derives from (the configuration's seed).
ALTER TABLE session ADD COLUMN study_seed INTEGER;
-- Derived from study_seed and the participant's group: the seed the group's screens were drawn
-- from (session.seed is the participant's own derived seed: start phases, practice, observer).
ALTER TABLE session ADD COLUMN plan_seed INTEGER;
-- The Latin-square row: the walker at screen position p of the group's plan is shown at
-- position (p + position_rotation) mod 4 (positions 0..3: top_left, top_right, bottom_left, bottom_right).
ALTER TABLE session ADD COLUMN position_rotation INTEGER CHECK (position_rotation BETWEEN 0 AND 3);
