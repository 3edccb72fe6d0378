#include "db/internal/migrations.h"

namespace flowarrest::db::internal {
namespace {

// Timestamps are ISO 8601 UTC text with milliseconds: readable in sqlite3, sortable, and
// understood by julianday() for durations.
constexpr std::string_view kVersion1 = R"sql(
CREATE TABLE campaigns (
  id          INTEGER PRIMARY KEY,
  name        TEXT NOT NULL UNIQUE,
  config_json TEXT NOT NULL,
  created_at  TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
  updated_at  TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now'))
);

CREATE TABLE runs (
  id           INTEGER PRIMARY KEY,
  hash         TEXT NOT NULL UNIQUE,
  spec_json    TEXT NOT NULL,
  mu_s         REAL NOT NULL,
  stress_ratio REAL NOT NULL,
  pressure     REAL NOT NULL,
  n            INTEGER NOT NULL,
  seed         INTEGER NOT NULL,
  status       TEXT NOT NULL DEFAULT 'queued'
               CHECK (status IN ('queued', 'running', 'done', 'failed', 'lost')),
  attempts     INTEGER NOT NULL DEFAULT 0,
  created_at   TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
  started_at   TEXT,
  finished_at  TEXT,
  worker_host  TEXT,
  worker_pid   INTEGER,
  error        TEXT
);
CREATE INDEX runs_by_status ON runs (status);
CREATE INDEX runs_by_state_point ON runs (mu_s, stress_ratio, pressure, n);

-- The primary key also serves "the runs of campaign C"; run_id has its own index for
-- "the campaigns of run R".
CREATE TABLE campaign_runs (
  campaign_id INTEGER NOT NULL REFERENCES campaigns (id) ON DELETE CASCADE,
  run_id      INTEGER NOT NULL REFERENCES runs (id) ON DELETE CASCADE,
  PRIMARY KEY (campaign_id, run_id)
) WITHOUT ROWID;
CREATE INDEX campaign_runs_by_run ON campaign_runs (run_id);

CREATE TABLE results (
  run_id       INTEGER PRIMARY KEY REFERENCES runs (id) ON DELETE CASCADE,
  outcome      TEXT NOT NULL CHECK (outcome IN ('arrest', 'flow', 'undecided', 'failed')),
  t_arrest_tc  REAL,
  phi REAL, phi_err REAL,
  mu  REAL, mu_err  REAL,
  p   REAL, p_err   REAL,
  tau REAL, tau_err REAL,
  Z   REAL, Z_err   REAL,
  ac  REAL, ac_err  REAL,
  gdot REAL, gdot_err REAL,
  I   REAL, I_err   REAL,
  sxx REAL, sxx_err REAL,
  syy REAL, syy_err REAL,
  szz REAL, szz_err REAL,
  sxy REAL, sxy_err REAL,
  sxz REAL, sxz_err REAL,
  syz REAL, syz_err REAL,
  Axx REAL, Axx_err REAL,
  Ayy REAL, Ayy_err REAL,
  Azz REAL, Azz_err REAL,
  Axy REAL, Axy_err REAL,
  Axz REAL, Axz_err REAL,
  Ayz REAL, Ayz_err REAL,
  strain       REAL NOT NULL,
  steps        INTEGER NOT NULL,
  wall_seconds REAL NOT NULL,
  summary_json TEXT NOT NULL
);

CREATE TABLE timeseries (
  run_id  INTEGER NOT NULL REFERENCES runs (id) ON DELETE CASCADE,
  time_tc REAL NOT NULL,
  phi REAL, mu REAL, p REAL, gdot REAL, I REAL, Z REAL
);
CREATE INDEX timeseries_by_run ON timeseries (run_id, time_tc);

CREATE TABLE critical_values (
  id          INTEGER PRIMARY KEY,
  campaign_id INTEGER NOT NULL REFERENCES campaigns (id) ON DELETE CASCADE,
  mu_s        REAL NOT NULL,
  pressure    REAL NOT NULL,
  n           INTEGER NOT NULL,
  name        TEXT NOT NULL,
  value       REAL,
  error       REAL NOT NULL DEFAULT 0,
  bound       TEXT NOT NULL DEFAULT '',
  note        TEXT NOT NULL DEFAULT '',
  computed_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
  UNIQUE (campaign_id, mu_s, pressure, n, name)
);

CREATE VIEW state_points AS
SELECT
  cr.campaign_id,
  c.name AS campaign,
  r.mu_s, r.stress_ratio, r.pressure, r.n,
  count(*) AS runs,
  count(*) FILTER (WHERE r.status = 'done') AS done,
  count(*) FILTER (WHERE r.status = 'done' AND res.outcome = 'arrest') AS arrested,
  count(*) FILTER (WHERE r.status = 'done' AND res.outcome = 'flow') AS flowing,
  count(*) FILTER (WHERE r.status = 'done' AND res.outcome = 'undecided') AS undecided,
  count(*) FILTER (WHERE r.status = 'done' AND res.outcome = 'failed') AS failed,
  CASE
    WHEN count(*) FILTER (WHERE r.status = 'done') < count(*) THEN 'pending'
    WHEN count(*) FILTER (WHERE r.status = 'done' AND res.outcome = 'arrest') = count(*)
      THEN 'arrest'
    WHEN count(*) FILTER (WHERE r.status = 'done' AND res.outcome = 'flow') = count(*)
      THEN 'flow'
    ELSE 'mixed'
  END AS outcome,
  avg(res.t_arrest_tc) FILTER (WHERE r.status = 'done' AND res.outcome = 'arrest')
    AS mean_t_arrest_tc,
  avg(res.phi) FILTER (WHERE r.status = 'done') AS phi,
  avg(res.mu)  FILTER (WHERE r.status = 'done') AS mu,
  avg(res.p)   FILTER (WHERE r.status = 'done') AS p,
  avg(res.tau) FILTER (WHERE r.status = 'done') AS tau,
  avg(res.Z)   FILTER (WHERE r.status = 'done') AS Z,
  avg(res.ac)  FILTER (WHERE r.status = 'done') AS ac,
  avg(res.gdot) FILTER (WHERE r.status = 'done') AS gdot,
  avg(res.I)   FILTER (WHERE r.status = 'done') AS I,
  avg(res.sxx) FILTER (WHERE r.status = 'done') AS sxx,
  avg(res.syy) FILTER (WHERE r.status = 'done') AS syy,
  avg(res.szz) FILTER (WHERE r.status = 'done') AS szz,
  avg(res.sxy) FILTER (WHERE r.status = 'done') AS sxy,
  avg(res.sxz) FILTER (WHERE r.status = 'done') AS sxz,
  avg(res.syz) FILTER (WHERE r.status = 'done') AS syz,
  avg(res.Axx) FILTER (WHERE r.status = 'done') AS Axx,
  avg(res.Ayy) FILTER (WHERE r.status = 'done') AS Ayy,
  avg(res.Azz) FILTER (WHERE r.status = 'done') AS Azz,
  avg(res.Axy) FILTER (WHERE r.status = 'done') AS Axy,
  avg(res.Axz) FILTER (WHERE r.status = 'done') AS Axz,
  avg(res.Ayz) FILTER (WHERE r.status = 'done') AS Ayz
FROM campaign_runs cr
JOIN campaigns c ON c.id = cr.campaign_id
JOIN runs r ON r.id = cr.run_id
LEFT JOIN results res ON res.run_id = r.id
GROUP BY cr.campaign_id, r.mu_s, r.stress_ratio, r.pressure, r.n;

CREATE VIEW critical AS
SELECT
  c.name AS campaign,
  cv.mu_s, cv.pressure, cv.n, cv.name,
  cv.value, cv.error, cv.bound,
  CASE WHEN cv.value IS NULL THEN 'unbracketed ' || cv.bound
       ELSE printf('%.6g +- %.2g', cv.value, cv.error)
  END AS shown,
  cv.note, cv.computed_at,
  cv.campaign_id
FROM critical_values cv
JOIN campaigns c ON c.id = cv.campaign_id;
)sql";


// A failed run (its packing blown apart, say) describes no steady state: a state point's means
// leave it out, and a point whose runs all failed is 'failed'. Version 1 averaged such runs in
// and called an all-failed point 'mixed'. A failed seed among others still makes a point mixed.
constexpr std::string_view kVersion2 = R"sql(
DROP VIEW state_points;
CREATE VIEW state_points AS
SELECT
  cr.campaign_id,
  c.name AS campaign,
  r.mu_s, r.stress_ratio, r.pressure, r.n,
  count(*) AS runs,
  count(*) FILTER (WHERE r.status = 'done') AS done,
  count(*) FILTER (WHERE r.status = 'done' AND res.outcome = 'arrest') AS arrested,
  count(*) FILTER (WHERE r.status = 'done' AND res.outcome = 'flow') AS flowing,
  count(*) FILTER (WHERE r.status = 'done' AND res.outcome = 'undecided') AS undecided,
  count(*) FILTER (WHERE r.status = 'done' AND res.outcome = 'failed') AS failed,
  CASE
    WHEN count(*) FILTER (WHERE r.status = 'done') < count(*) THEN 'pending'
    WHEN count(*) FILTER (WHERE res.outcome = 'failed') = count(*) THEN 'failed'
    WHEN count(*) FILTER (WHERE res.outcome = 'arrest') = count(*) THEN 'arrest'
    WHEN count(*) FILTER (WHERE res.outcome = 'flow') = count(*) THEN 'flow'
    ELSE 'mixed'
  END AS outcome,
  avg(res.t_arrest_tc) FILTER (WHERE r.status = 'done' AND res.outcome = 'arrest')
    AS mean_t_arrest_tc,
  avg(res.phi) FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS phi,
  avg(res.mu)  FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS mu,
  avg(res.p)   FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS p,
  avg(res.tau) FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS tau,
  avg(res.Z)   FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS Z,
  avg(res.ac)  FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS ac,
  avg(res.gdot) FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS gdot,
  avg(res.I)   FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS I,
  avg(res.sxx) FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS sxx,
  avg(res.syy) FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS syy,
  avg(res.szz) FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS szz,
  avg(res.sxy) FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS sxy,
  avg(res.sxz) FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS sxz,
  avg(res.syz) FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS syz,
  avg(res.Axx) FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS Axx,
  avg(res.Ayy) FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS Ayy,
  avg(res.Azz) FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS Azz,
  avg(res.Axy) FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS Axy,
  avg(res.Axz) FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS Axz,
  avg(res.Ayz) FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS Ayz
FROM campaign_runs cr
JOIN campaigns c ON c.id = cr.campaign_id
JOIN runs r ON r.id = cr.run_id
LEFT JOIN results res ON res.run_id = r.id
GROUP BY cr.campaign_id, r.mu_s, r.stress_ratio, r.pressure, r.n;
)sql";

// At 10^5 runs, counting a campaign's runs per status walks all of them, and the manager
// counts after every completion: the counts are kept up to date by triggers instead, on every
// change of a run's status or of a campaign's membership, whoever makes it. A run deleted goes
// out of its campaigns first, while its status can still be read. A boundary's state points
// (one mu_s, p_a, N across stress ratios), which the manager reads after each completion,
// come from their own index. A result's row is mostly its summary's JSON (some 3 kB, about a
// page), so the state points read their columns from an index that holds them alone, a tenth
// of the pages; SQLite would not choose it by itself (INDEXED BY).
constexpr std::string_view kVersion3 = R"sql(
CREATE TABLE campaign_status_counts (
  campaign_id INTEGER NOT NULL REFERENCES campaigns (id) ON DELETE CASCADE,
  status      TEXT NOT NULL,
  runs        INTEGER NOT NULL,
  PRIMARY KEY (campaign_id, status)
) WITHOUT ROWID;

INSERT INTO campaign_status_counts (campaign_id, status, runs)
SELECT cr.campaign_id, r.status, count(*)
FROM campaign_runs cr JOIN runs r ON r.id = cr.run_id
GROUP BY cr.campaign_id, r.status;

CREATE TRIGGER campaign_run_added AFTER INSERT ON campaign_runs
BEGIN
  INSERT INTO campaign_status_counts (campaign_id, status, runs)
  SELECT NEW.campaign_id, status, 1 FROM runs WHERE id = NEW.run_id
  ON CONFLICT (campaign_id, status) DO UPDATE SET runs = runs + 1;
END;

CREATE TRIGGER campaign_run_removed AFTER DELETE ON campaign_runs
BEGIN
  UPDATE campaign_status_counts SET runs = runs - 1
  WHERE campaign_id = OLD.campaign_id AND status = (SELECT status FROM runs WHERE id = OLD.run_id);
END;

CREATE TRIGGER run_leaves_its_campaigns BEFORE DELETE ON runs
BEGIN
  DELETE FROM campaign_runs WHERE run_id = OLD.id;
END;

CREATE TRIGGER run_status_changed AFTER UPDATE OF status ON runs WHEN OLD.status IS NOT NEW.status
BEGIN
  UPDATE campaign_status_counts SET runs = runs - 1
  WHERE status = OLD.status AND campaign_id IN (SELECT campaign_id FROM campaign_runs WHERE run_id = NEW.id);
  INSERT INTO campaign_status_counts (campaign_id, status, runs)
  SELECT campaign_id, NEW.status, 1 FROM campaign_runs WHERE run_id = NEW.id
  ON CONFLICT (campaign_id, status) DO UPDATE SET runs = runs + 1;
END;

-- With the status, in id order within a state point: state points read no run's row.
CREATE INDEX runs_by_boundary ON runs (mu_s, pressure, n, stress_ratio, id, status);
DROP INDEX runs_by_state_point;
CREATE INDEX runs_by_state_point ON runs (mu_s, stress_ratio, pressure, n, id, status);

-- wall_seconds early, so that the ETA's mean of it reads no further into each entry.
CREATE INDEX results_for_state_points ON results (
  run_id, wall_seconds, outcome, t_arrest_tc,
  phi, phi_err, mu, mu_err, p, p_err, tau, tau_err, Z, Z_err,
  ac, ac_err, gdot, gdot_err, I, I_err, sxx, sxx_err, syy, syy_err,
  szz, szz_err, sxy, sxy_err, sxz, sxz_err, syz, syz_err, Axx, Axx_err,
  Ayy, Ayy_err, Azz, Azz_err, Axy, Axy_err, Axz, Axz_err, Ayz, Ayz_err
);

DROP VIEW state_points;
CREATE VIEW state_points AS
SELECT
  cr.campaign_id,
  c.name AS campaign,
  r.mu_s, r.stress_ratio, r.pressure, r.n,
  count(*) AS runs,
  count(*) FILTER (WHERE r.status = 'done') AS done,
  count(*) FILTER (WHERE r.status = 'done' AND res.outcome = 'arrest') AS arrested,
  count(*) FILTER (WHERE r.status = 'done' AND res.outcome = 'flow') AS flowing,
  count(*) FILTER (WHERE r.status = 'done' AND res.outcome = 'undecided') AS undecided,
  count(*) FILTER (WHERE r.status = 'done' AND res.outcome = 'failed') AS failed,
  CASE
    WHEN count(*) FILTER (WHERE r.status = 'done') < count(*) THEN 'pending'
    WHEN count(*) FILTER (WHERE res.outcome = 'failed') = count(*) THEN 'failed'
    WHEN count(*) FILTER (WHERE res.outcome = 'arrest') = count(*) THEN 'arrest'
    WHEN count(*) FILTER (WHERE res.outcome = 'flow') = count(*) THEN 'flow'
    ELSE 'mixed'
  END AS outcome,
  avg(res.t_arrest_tc) FILTER (WHERE r.status = 'done' AND res.outcome = 'arrest')
    AS mean_t_arrest_tc,
  avg(res.phi) FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS phi,
  avg(res.mu)  FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS mu,
  avg(res.p)   FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS p,
  avg(res.tau) FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS tau,
  avg(res.Z)   FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS Z,
  avg(res.ac)  FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS ac,
  avg(res.gdot) FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS gdot,
  avg(res.I)   FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS I,
  avg(res.sxx) FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS sxx,
  avg(res.syy) FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS syy,
  avg(res.szz) FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS szz,
  avg(res.sxy) FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS sxy,
  avg(res.sxz) FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS sxz,
  avg(res.syz) FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS syz,
  avg(res.Axx) FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS Axx,
  avg(res.Ayy) FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS Ayy,
  avg(res.Azz) FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS Azz,
  avg(res.Axy) FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS Axy,
  avg(res.Axz) FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS Axz,
  avg(res.Ayz) FILTER (WHERE r.status = 'done' AND res.outcome <> 'failed') AS Ayz
FROM campaign_runs cr
JOIN campaigns c ON c.id = cr.campaign_id
JOIN runs r ON r.id = cr.run_id
LEFT JOIN results res INDEXED BY results_for_state_points ON res.run_id = r.id
GROUP BY cr.campaign_id, r.mu_s, r.stress_ratio, r.pressure, r.n;
)sql";

// The same rows, value for value, in half the time at 10^5 runs. The view walks each
// campaign's runs in the order of runs_by_state_point, which is its grouping's, instead of
// sorting 10^5 rows of some 40 columns first; and it joins a run's result only when the run is
// done, so that each of its 26 filtered aggregates tests the outcome alone, not the status too.
constexpr std::string_view kVersion4 = R"sql(
DROP VIEW state_points;
CREATE VIEW state_points AS
SELECT
  c.id AS campaign_id,
  c.name AS campaign,
  r.mu_s, r.stress_ratio, r.pressure, r.n,
  count(*) AS runs,
  count(*) FILTER (WHERE r.status = 'done') AS done,
  count(*) FILTER (WHERE res.outcome = 'arrest') AS arrested,
  count(*) FILTER (WHERE res.outcome = 'flow') AS flowing,
  count(*) FILTER (WHERE res.outcome = 'undecided') AS undecided,
  count(*) FILTER (WHERE res.outcome = 'failed') AS failed,
  CASE
    WHEN count(*) FILTER (WHERE r.status = 'done') < count(*) THEN 'pending'
    WHEN count(*) FILTER (WHERE res.outcome = 'failed') = count(*) THEN 'failed'
    WHEN count(*) FILTER (WHERE res.outcome = 'arrest') = count(*) THEN 'arrest'
    WHEN count(*) FILTER (WHERE res.outcome = 'flow') = count(*) THEN 'flow'
    ELSE 'mixed'
  END AS outcome,
  avg(res.t_arrest_tc) FILTER (WHERE res.outcome = 'arrest')
    AS mean_t_arrest_tc,
  avg(res.phi) FILTER (WHERE res.outcome <> 'failed') AS phi,
  avg(res.mu)  FILTER (WHERE res.outcome <> 'failed') AS mu,
  avg(res.p)   FILTER (WHERE res.outcome <> 'failed') AS p,
  avg(res.tau) FILTER (WHERE res.outcome <> 'failed') AS tau,
  avg(res.Z)   FILTER (WHERE res.outcome <> 'failed') AS Z,
  avg(res.ac)  FILTER (WHERE res.outcome <> 'failed') AS ac,
  avg(res.gdot) FILTER (WHERE res.outcome <> 'failed') AS gdot,
  avg(res.I)   FILTER (WHERE res.outcome <> 'failed') AS I,
  avg(res.sxx) FILTER (WHERE res.outcome <> 'failed') AS sxx,
  avg(res.syy) FILTER (WHERE res.outcome <> 'failed') AS syy,
  avg(res.szz) FILTER (WHERE res.outcome <> 'failed') AS szz,
  avg(res.sxy) FILTER (WHERE res.outcome <> 'failed') AS sxy,
  avg(res.sxz) FILTER (WHERE res.outcome <> 'failed') AS sxz,
  avg(res.syz) FILTER (WHERE res.outcome <> 'failed') AS syz,
  avg(res.Axx) FILTER (WHERE res.outcome <> 'failed') AS Axx,
  avg(res.Ayy) FILTER (WHERE res.outcome <> 'failed') AS Ayy,
  avg(res.Azz) FILTER (WHERE res.outcome <> 'failed') AS Azz,
  avg(res.Axy) FILTER (WHERE res.outcome <> 'failed') AS Axy,
  avg(res.Axz) FILTER (WHERE res.outcome <> 'failed') AS Axz,
  avg(res.Ayz) FILTER (WHERE res.outcome <> 'failed') AS Ayz
FROM campaigns c
CROSS JOIN runs r INDEXED BY runs_by_state_point
CROSS JOIN campaign_runs cr ON cr.campaign_id = c.id AND cr.run_id = r.id
LEFT JOIN results res INDEXED BY results_for_state_points ON res.run_id = r.id AND r.status = 'done'
GROUP BY c.id, r.mu_s, r.stress_ratio, r.pressure, r.n;
)sql";

// Several estimators (the bracket, the outcome model, the censored arrest-time model) store
// their estimates of the same name side by side, each with its settings and, where it has
// them, 68% and 95% confidence intervals (an end the data do not bound is -inf or +inf, which
// SQLite keeps as REAL). SQLite cannot change a UNIQUE constraint in place: the table is
// rebuilt, its rows kept as the bracket's. The estimators read every done run with how long it
// ran (steps x dt / collision_time, from the summary's JSON, some 3 kB a run): at 10^5 runs,
// reading that from every result's row each time costs a whole pass over the results, so a
// trigger keeps it in a table of its own, filled here once; and the boundary index carries the
// seed, so that the runs are read from it without their rows.
constexpr std::string_view kVersion5 = R"sql(
DROP VIEW critical;
CREATE TABLE critical_values_v5 (
  id          INTEGER PRIMARY KEY,
  campaign_id INTEGER NOT NULL REFERENCES campaigns (id) ON DELETE CASCADE,
  mu_s        REAL NOT NULL,
  pressure    REAL NOT NULL,
  n           INTEGER NOT NULL,
  method      TEXT NOT NULL DEFAULT 'bracket',
  name        TEXT NOT NULL,
  value       REAL,
  error       REAL NOT NULL DEFAULT 0,
  bound       TEXT NOT NULL DEFAULT '',
  note        TEXT NOT NULL DEFAULT '',
  low68       REAL,
  high68      REAL,
  low95       REAL,
  high95      REAL,
  settings    TEXT NOT NULL DEFAULT '',
  computed_at TEXT NOT NULL DEFAULT (strftime('%Y-%m-%dT%H:%M:%fZ', 'now')),
  UNIQUE (campaign_id, mu_s, pressure, n, method, name)
);
INSERT INTO critical_values_v5 (id, campaign_id, mu_s, pressure, n, method, name, value, error, bound, note,
                                computed_at)
SELECT id, campaign_id, mu_s, pressure, n, 'bracket', name, value, error, bound, note, computed_at
FROM critical_values ORDER BY id;
DROP TABLE critical_values;
ALTER TABLE critical_values_v5 RENAME TO critical_values;

CREATE VIEW critical AS
SELECT
  c.name AS campaign,
  cv.mu_s, cv.pressure, cv.n, cv.method, cv.name,
  cv.value, cv.error, cv.bound,
  cv.low68, cv.high68, cv.low95, cv.high95,
  CASE WHEN cv.value IS NULL THEN 'unbracketed ' || cv.bound
       WHEN cv.low95 IS NOT NULL AND cv.high95 IS NOT NULL
         THEN printf('%.6g [%.6g, %.6g]', cv.value, cv.low95, cv.high95)
       ELSE printf('%.6g +- %.2g', cv.value, cv.error)
  END AS shown,
  cv.note, cv.computed_at,
  cv.campaign_id
FROM critical_values cv
JOIN campaigns c ON c.id = cv.campaign_id;

CREATE TABLE result_durations (
  run_id      INTEGER PRIMARY KEY REFERENCES results (run_id) ON DELETE CASCADE,
  duration_tc REAL
);
INSERT INTO result_durations (run_id, duration_tc)
SELECT run_id,
       CASE WHEN json_valid(summary_json)
         THEN steps * json_extract(summary_json, '$.dt') / json_extract(summary_json, '$.collision_time') END
FROM results;

CREATE TRIGGER result_added AFTER INSERT ON results
BEGIN
  INSERT OR REPLACE INTO result_durations (run_id, duration_tc)
  VALUES (NEW.run_id,
          CASE WHEN json_valid(NEW.summary_json)
            THEN NEW.steps * json_extract(NEW.summary_json, '$.dt') / json_extract(NEW.summary_json, '$.collision_time')
          END);
END;

CREATE TRIGGER result_changed AFTER UPDATE OF steps, summary_json ON results
BEGIN
  INSERT OR REPLACE INTO result_durations (run_id, duration_tc)
  VALUES (NEW.run_id,
          CASE WHEN json_valid(NEW.summary_json)
            THEN NEW.steps * json_extract(NEW.summary_json, '$.dt') / json_extract(NEW.summary_json, '$.collision_time')
          END);
END;

DROP INDEX runs_by_boundary;
CREATE INDEX runs_by_boundary ON runs (mu_s, pressure, n, stress_ratio, id, status, seed);
)sql";

// Which design chose each group of seeds that refinement added (the initial grid's have no
// row): seeds first_seed .. first_seed + seeds - 1 at one state point, the ordinal-th group the
// boundary's refinement added (from 0), so that the order of the choices can be replayed. A
// design may add seeds to a point that holds runs already, so a point can have several rows.
constexpr std::string_view kVersion6 = R"sql(
CREATE TABLE refinement_points (
  campaign_id  INTEGER NOT NULL REFERENCES campaigns (id) ON DELETE CASCADE,
  mu_s         REAL NOT NULL,
  pressure     REAL NOT NULL,
  n            INTEGER NOT NULL,
  stress_ratio REAL NOT NULL,
  first_seed   INTEGER NOT NULL,
  seeds        INTEGER NOT NULL CHECK (seeds >= 1),
  ordinal      INTEGER NOT NULL CHECK (ordinal >= 0),
  design       TEXT NOT NULL,
  reason       TEXT NOT NULL DEFAULT '',
  PRIMARY KEY (campaign_id, mu_s, pressure, n, stress_ratio, first_seed)
) WITHOUT ROWID;
)sql";

// A run started from another run's final state (a protocol path) records its parent, so that a
// path can be followed through the database both ways.
constexpr std::string_view kVersion7 = R"sql(
ALTER TABLE runs ADD COLUMN parent_run_id INTEGER REFERENCES runs (id);
CREATE INDEX runs_by_parent ON runs (parent_run_id) WHERE parent_run_id IS NOT NULL;
)sql";

// What a protocol path's transient is read from: the shear strain accumulated since the run's
// start (signed, so that a reversal's strain counts from it), the shear stress and the fabric's
// shear component, both signed, and the fabric anisotropy. Rows of older runs keep NULL there.
constexpr std::string_view kVersion8 = R"sql(
ALTER TABLE timeseries ADD COLUMN strain REAL;
ALTER TABLE timeseries ADD COLUMN sxy REAL;
ALTER TABLE timeseries ADD COLUMN Axy REAL;
ALTER TABLE timeseries ADD COLUMN ac REAL;
)sql";

}  // namespace

const std::vector<Migration>& migrations() {
  static const std::vector<Migration> all = {
      {1, "campaigns, runs, results, time series, critical values", kVersion1},
      {2, "state points leave failed runs out", kVersion2},
      {3, "run counts per campaign and status kept by triggers; runs indexed by boundary; state points read results from an index", kVersion3},
      {4, "the state points view joins a result only for a done run", kVersion4},
      {5, "critical values carry their method, confidence intervals and settings; run durations kept for the estimators", kVersion5},
      {6, "the design that chose each state point refinement added", kVersion6},
      {7, "each run's parent run, for runs started from another's final state", kVersion7},
      {8, "time series carry the signed shear strain, shear stress and fabric shear component, and the anisotropy", kVersion8},
  };
  return all;
}

}  // namespace flowarrest::db::internal
