#include "reports/bench/bench_history.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <ctime>
#include <map>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <sqlite3.h>

#include "base/file_write.hpp"
#include "model/instance.hpp"

namespace multigoal {

namespace {

constexpr int kSchemaVersion = 2;

const char* const kSchema = R"(
CREATE TABLE IF NOT EXISTS meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE IF NOT EXISTS runs(
  id INTEGER PRIMARY KEY,
  suite TEXT NOT NULL, suite_file TEXT NOT NULL, suite_hash TEXT NOT NULL,
  commit_id TEXT NOT NULL, binary TEXT NOT NULL,
  machine TEXT NOT NULL, cpu TEXT NOT NULL, cores INTEGER NOT NULL, jobs INTEGER NOT NULL,
  started_at TEXT NOT NULL, ended_at TEXT,
  state TEXT NOT NULL CHECK(state IN ('running', 'interrupted', 'complete')),
  tasks_total INTEGER NOT NULL,
  shard_index INTEGER NOT NULL DEFAULT 0, shard_count INTEGER NOT NULL DEFAULT 1,
  batch TEXT NOT NULL DEFAULT '', merged_shards INTEGER NOT NULL DEFAULT 0);
CREATE TABLE IF NOT EXISTS tasks(
  id INTEGER PRIMARY KEY,
  run_id INTEGER NOT NULL REFERENCES runs(id),
  task_key TEXT NOT NULL,
  instance TEXT NOT NULL, method TEXT NOT NULL, seed INTEGER,
  command TEXT NOT NULL,
  status TEXT NOT NULL,
  energy REAL, visit_order TEXT NOT NULL, wall_time_s REAL, process_time_s REAL NOT NULL,
  nlp_solves INTEGER NOT NULL, exit_code INTEGER NOT NULL,
  started_at TEXT NOT NULL, ended_at TEXT NOT NULL,
  error TEXT NOT NULL, result_json TEXT,
  node TEXT NOT NULL DEFAULT '', time_samples TEXT NOT NULL DEFAULT '', cpu_time_s REAL, max_rss_mb REAL,
  UNIQUE(run_id, task_key));
CREATE INDEX IF NOT EXISTS runs_by_suite ON runs(suite, id);
)";

// Version 1 to 2: shards, batches and merges on runs; node, time samples, CPU time and
// peak memory on tasks.
// A version-1 task ran on its run's machine.
const char* const kUpgradeFrom1 = R"(
ALTER TABLE runs ADD COLUMN shard_index INTEGER NOT NULL DEFAULT 0;
ALTER TABLE runs ADD COLUMN shard_count INTEGER NOT NULL DEFAULT 1;
ALTER TABLE runs ADD COLUMN batch TEXT NOT NULL DEFAULT '';
ALTER TABLE runs ADD COLUMN merged_shards INTEGER NOT NULL DEFAULT 0;
ALTER TABLE tasks ADD COLUMN node TEXT NOT NULL DEFAULT '';
ALTER TABLE tasks ADD COLUMN time_samples TEXT NOT NULL DEFAULT '';
ALTER TABLE tasks ADD COLUMN cpu_time_s REAL;
ALTER TABLE tasks ADD COLUMN max_rss_mb REAL;
UPDATE tasks SET node = (SELECT machine FROM runs WHERE runs.id = tasks.run_id);
UPDATE meta SET value = '2' WHERE key = 'schema_version';
)";

class Statement {
 public:
  Statement(sqlite3* db, const char* sql) : db_(db) {
    if (sqlite3_prepare_v2(db, sql, -1, &s_, nullptr) != SQLITE_OK)
      throw std::runtime_error(std::string("SQLite: ") + sqlite3_errmsg(db));
  }
  ~Statement() { sqlite3_finalize(s_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int i, const std::string& v) {
    return check(sqlite3_bind_text(s_, i, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
  }
  Statement& bind(int i, std::int64_t v) { return check(sqlite3_bind_int64(s_, i, v)); }
  Statement& bind(int i, int v) { return bind(i, static_cast<std::int64_t>(v)); }
  Statement& bind(int i, double v) { return check(sqlite3_bind_double(s_, i, v)); }
  Statement& bind(int i, const std::optional<double>& v) {
    return v ? bind(i, *v) : check(sqlite3_bind_null(s_, i));
  }
  Statement& bind_or_null(int i, const std::string& v) {
    return v.empty() ? check(sqlite3_bind_null(s_, i)) : bind(i, v);
  }

  // true: a row is there; false: done.
  bool step() {
    const int rc = sqlite3_step(s_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    throw std::runtime_error(std::string("SQLite: ") + sqlite3_errmsg(db_));
  }

  bool null(int col) const { return sqlite3_column_type(s_, col) == SQLITE_NULL; }
  std::int64_t integer(int col) const { return sqlite3_column_int64(s_, col); }
  double real(int col) const { return sqlite3_column_double(s_, col); }
  std::optional<double> optional_real(int col) const { return null(col) ? std::nullopt : std::optional(real(col)); }
  std::string text(int col) const {
    const unsigned char* t = sqlite3_column_text(s_, col);
    return t ? reinterpret_cast<const char*>(t) : "";
  }

 private:
  Statement& check(int rc) {
    if (rc != SQLITE_OK) throw std::runtime_error(std::string("SQLite: ") + sqlite3_errmsg(db_));
    return *this;
  }
  sqlite3* db_;
  sqlite3_stmt* s_ = nullptr;
};

std::string order_text(const std::vector<int>& order) {
  std::string s;
  for (int id : order) s += (s.empty() ? "" : " ") + std::to_string(id);
  return s;
}

std::string samples_text(const std::vector<double>& samples) {
  return samples.empty() ? std::string() : nlohmann::json(samples).dump();
}

std::vector<double> samples_from_text(const std::string& text) {
  if (text.empty()) return {};
  try {
    return nlohmann::json::parse(text).get<std::vector<double>>();
  } catch (const std::exception&) {
    return {};  // an unreadable list loses only the spread, not the row
  }
}

std::vector<int> order_from_text(const std::string& text) {
  std::vector<int> order;
  std::istringstream in(text);
  for (int id; in >> id;) order.push_back(id);
  return order;
}

const char* const kRunColumns =
    "id, suite, suite_file, suite_hash, commit_id, binary, machine, cpu, cores, jobs, started_at, ended_at, state, "
    "tasks_total, (SELECT COUNT(*) FROM tasks WHERE tasks.run_id = runs.id), shard_index, shard_count, batch, "
    "merged_shards";

RunRecord read_run(const Statement& s) {
  RunRecord r;
  r.id = s.integer(0);
  r.suite = s.text(1);
  r.suite_file = s.text(2);
  r.suite_hash = s.text(3);
  r.commit = s.text(4);
  r.binary = s.text(5);
  r.machine = s.text(6);
  r.cpu = s.text(7);
  r.cores = static_cast<int>(s.integer(8));
  r.jobs = static_cast<int>(s.integer(9));
  r.started_at = s.text(10);
  r.ended_at = s.text(11);
  r.state = s.text(12);
  r.tasks_total = static_cast<int>(s.integer(13));
  r.tasks_recorded = static_cast<int>(s.integer(14));
  r.shard_index = static_cast<int>(s.integer(15));
  r.shard_count = static_cast<int>(s.integer(16));
  r.batch = s.text(17);
  r.merged_shards = static_cast<int>(s.integer(18));
  return r;
}

}  // namespace

std::string utc_now() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

BenchHistory::BenchHistory(const std::string& path, bool create) : path_(path) {
  // SQLite would open a device or a folder's name; only a regular file is a history.
  if (create) {
    try {
      check_output_file(path);
    } catch (const InputError& e) {
      throw InputError(std::string("--db: ") + e.what());
    }
  } else {
    struct stat st{};
    if (::stat(path.c_str(), &st) != 0) throw InputError("--db: history '" + path + "' does not exist");
    if (!S_ISREG(st.st_mode)) throw InputError("--db: '" + path + "' is not a file");
  }
  const int flags = SQLITE_OPEN_READWRITE | (create ? SQLITE_OPEN_CREATE : 0);
  const int rc = sqlite3_open_v2(path.c_str(), &db_, flags, nullptr);
  auto refuse = [this, &path](const std::string& why) {
    sqlite3_close_v2(db_);
    db_ = nullptr;
    throw InputError("--db: '" + path + "': " + why);
  };
  if (rc != SQLITE_OK) refuse(create ? std::string("cannot open or create: ") + sqlite3_errstr(rc)
                                     : std::string("cannot open: ") + sqlite3_errstr(rc));
  sqlite3_busy_timeout(db_, 10000);
  try {
    if (create) {
      if (sqlite3_db_readonly(db_, "main") == 1) refuse("is read-only");
      exec("PRAGMA journal_mode=WAL");
      exec("PRAGMA synchronous=FULL");
      // A write now, so that an unwritable file or folder is found before any task runs.
      exec("BEGIN IMMEDIATE");
      exec(kSchema);
      exec(("INSERT OR IGNORE INTO meta(key, value) VALUES('schema_version', '" + std::to_string(kSchemaVersion) +
            "')").c_str());
      exec("COMMIT");
    }
    std::string version;
    {
      Statement v(db_, "SELECT value FROM meta WHERE key = 'schema_version'");
      if (!v.step()) refuse("not a multigoal bench history (no schema version)");
      version = v.text(0);
    }
    if (version == "1") {
      exec("BEGIN IMMEDIATE");
      try {
        exec(kUpgradeFrom1);
        exec("COMMIT");
      } catch (const std::runtime_error& e) {
        exec("ROLLBACK");
        refuse(std::string("schema version 1 could not be upgraded to 2: ") + e.what());
      }
      version = "2";
    }
    if (version != std::to_string(kSchemaVersion))
      refuse("schema version " + version + ", this multigoal reads version " + std::to_string(kSchemaVersion));
  } catch (const std::runtime_error& e) {
    if (dynamic_cast<const InputError*>(&e)) throw;
    refuse(create ? std::string("cannot be written as a bench history: ") + e.what()
                  : std::string("not a multigoal bench history: ") + e.what());
  }
}

BenchHistory::~BenchHistory() { sqlite3_close_v2(db_); }

void BenchHistory::exec(const char* sql) const {
  char* message = nullptr;
  if (sqlite3_exec(db_, sql, nullptr, nullptr, &message) != SQLITE_OK) {
    const std::string what = message ? message : sqlite3_errmsg(db_);
    sqlite3_free(message);
    throw std::runtime_error("SQLite: " + what);
  }
}

std::int64_t BenchHistory::begin_run(const RunRecord& r) {
  Statement s(db_,
              "INSERT INTO runs(suite, suite_file, suite_hash, commit_id, binary, machine, cpu, cores, jobs, "
              "started_at, ended_at, state, tasks_total, shard_index, shard_count, batch, merged_shards) "
              "VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  s.bind(1, r.suite).bind(2, r.suite_file).bind(3, r.suite_hash).bind(4, r.commit).bind(5, r.binary);
  s.bind(6, r.machine).bind(7, r.cpu).bind(8, r.cores).bind(9, r.jobs).bind(10, r.started_at);
  s.bind_or_null(11, r.ended_at).bind(12, r.state.empty() ? std::string("running") : r.state).bind(13, r.tasks_total);
  s.bind(14, r.shard_index).bind(15, r.shard_count).bind(16, r.batch).bind(17, r.merged_shards);
  s.step();
  return sqlite3_last_insert_rowid(db_);
}

void BenchHistory::set_run_state(std::int64_t run_id, const std::string& state, const std::string& ended_at) {
  Statement s(db_, "UPDATE runs SET state = ?, ended_at = ? WHERE id = ?");
  s.bind(1, state).bind_or_null(2, ended_at).bind(3, run_id);
  s.step();
}

void BenchHistory::insert_task(const TaskRecord& t) {
  Statement s(db_,
              "INSERT INTO tasks(run_id, task_key, instance, method, seed, command, status, energy, visit_order, "
              "wall_time_s, process_time_s, nlp_solves, exit_code, started_at, ended_at, error, result_json, node, "
              "time_samples, cpu_time_s, max_rss_mb) VALUES(?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  s.bind(1, t.run_id).bind(2, t.key).bind(3, t.instance).bind(4, t.method);
  if (t.seed) s.bind(5, static_cast<std::int64_t>(*t.seed));
  s.bind(6, t.command).bind(7, t.status).bind(8, t.energy).bind(9, order_text(t.order));
  s.bind(10, t.wall_time_s).bind(11, t.process_time_s).bind(12, t.nlp_solves).bind(13, t.exit_code);
  s.bind(14, t.started_at).bind(15, t.ended_at).bind(16, t.error).bind_or_null(17, t.result_json);
  s.bind(18, t.node).bind(19, samples_text(t.time_samples)).bind(20, t.cpu_time_s).bind(21, t.max_rss_mb);
  s.step();
}

void BenchHistory::record_task(const TaskRecord& t) {
  exec("BEGIN IMMEDIATE");
  try {
    insert_task(t);
    exec("COMMIT");
  } catch (...) {
    exec("ROLLBACK");
    throw;
  }
}

std::optional<RunRecord> BenchHistory::last_unfinished_run(const std::string& suite, int shard_index,
                                                            int shard_count) const {
  Statement s(db_, (std::string("SELECT ") + kRunColumns +
                    " FROM runs WHERE suite = ? AND state != 'complete' AND shard_index = ? AND shard_count = ? "
                    "AND merged_shards = 0 ORDER BY id DESC LIMIT 1")
                       .c_str());
  s.bind(1, suite).bind(2, shard_index).bind(3, shard_count);
  if (!s.step()) return std::nullopt;
  return read_run(s);
}

std::optional<RunRecord> BenchHistory::latest_batch_run(const std::string& suite, int shard_index, int shard_count,
                                                        const std::string& batch) const {
  Statement s(db_, (std::string("SELECT ") + kRunColumns +
                    " FROM runs WHERE suite = ? AND shard_index = ? AND shard_count = ? AND batch = ? "
                    "AND merged_shards = 0 ORDER BY id DESC LIMIT 1")
                       .c_str());
  s.bind(1, suite).bind(2, shard_index).bind(3, shard_count).bind(4, batch);
  if (!s.step()) return std::nullopt;
  return read_run(s);
}

std::optional<RunRecord> BenchHistory::merged_batch_run(const std::string& suite, const std::string& batch) const {
  Statement s(db_, (std::string("SELECT ") + kRunColumns +
                    " FROM runs WHERE suite = ? AND batch = ? AND merged_shards > 0 ORDER BY id DESC LIMIT 1")
                       .c_str());
  s.bind(1, suite).bind(2, batch);
  if (!s.step()) return std::nullopt;
  return read_run(s);
}

std::int64_t BenchHistory::store_merged_run(RunRecord run, const std::vector<TaskRecord>& tasks) {
  exec("BEGIN IMMEDIATE");
  try {
    if (run.id == 0) {
      run.id = begin_run(run);
    } else {
      Statement del(db_, "DELETE FROM tasks WHERE run_id = ?");
      del.bind(1, run.id);
      del.step();
      Statement up(db_,
                   "UPDATE runs SET machine = ?, cpu = ?, cores = ?, jobs = ?, started_at = ?, ended_at = ?, "
                   "state = ?, tasks_total = ?, merged_shards = ? WHERE id = ?");
      up.bind(1, run.machine).bind(2, run.cpu).bind(3, run.cores).bind(4, run.jobs).bind(5, run.started_at);
      up.bind_or_null(6, run.ended_at).bind(7, run.state).bind(8, run.tasks_total).bind(9, run.merged_shards);
      up.bind(10, run.id);
      up.step();
    }
    for (TaskRecord t : tasks) {
      t.run_id = run.id;
      insert_task(t);
    }
    exec("COMMIT");
  } catch (...) {
    exec("ROLLBACK");
    throw;
  }
  return run.id;
}

std::vector<std::int64_t> BenchHistory::prune_runs(const std::string& suite, int keep) {
  if (keep < 1) throw InputError("--keep: must be at least 1 (got " + std::to_string(keep) + ")");
  std::map<std::string, int> seen;  // per suite, newest first
  std::vector<std::int64_t> doomed;
  const std::vector<RunRecord> all = runs(suite);
  for (auto it = all.rbegin(); it != all.rend(); ++it)
    if (++seen[it->suite] > keep && it->state != "running") doomed.push_back(it->id);
  std::reverse(doomed.begin(), doomed.end());
  if (doomed.empty()) return doomed;
  exec("BEGIN IMMEDIATE");
  try {
    for (std::int64_t id : doomed) {
      Statement tasks(db_, "DELETE FROM tasks WHERE run_id = ?");
      tasks.bind(1, id);
      tasks.step();
      Statement run(db_, "DELETE FROM runs WHERE id = ?");
      run.bind(1, id);
      run.step();
    }
    exec("COMMIT");
  } catch (...) {
    exec("ROLLBACK");
    throw;
  }
  exec("VACUUM");  // give the space back: SQLite otherwise keeps the pages for reuse
  return doomed;
}

std::vector<RunRecord> BenchHistory::runs(const std::string& suite) const {
  Statement s(db_, (std::string("SELECT ") + kRunColumns + " FROM runs WHERE ? = '' OR suite = ? ORDER BY id").c_str());
  s.bind(1, suite).bind(2, suite);
  std::vector<RunRecord> out;
  while (s.step()) out.push_back(read_run(s));
  return out;
}

std::vector<TaskRecord> BenchHistory::tasks(std::int64_t run_id) const {
  Statement s(db_,
              "SELECT run_id, task_key, instance, method, seed, command, status, energy, visit_order, wall_time_s, "
              "process_time_s, nlp_solves, exit_code, started_at, ended_at, error, result_json, node, time_samples, "
              "cpu_time_s, max_rss_mb FROM tasks "
              "WHERE run_id = ? ORDER BY id");
  s.bind(1, run_id);
  std::vector<TaskRecord> out;
  while (s.step()) {
    TaskRecord t;
    t.run_id = s.integer(0);
    t.key = s.text(1);
    t.instance = s.text(2);
    t.method = s.text(3);
    if (!s.null(4)) t.seed = static_cast<std::uint64_t>(s.integer(4));
    t.command = s.text(5);
    t.status = s.text(6);
    t.energy = s.optional_real(7);
    t.order = order_from_text(s.text(8));
    t.wall_time_s = s.optional_real(9);
    t.process_time_s = s.real(10);
    t.nlp_solves = static_cast<int>(s.integer(11));
    t.exit_code = static_cast<int>(s.integer(12));
    t.started_at = s.text(13);
    t.ended_at = s.text(14);
    t.error = s.text(15);
    t.result_json = s.text(16);
    t.node = s.text(17);
    t.time_samples = samples_from_text(s.text(18));
    t.cpu_time_s = s.optional_real(19);
    t.max_rss_mb = s.optional_real(20);
    out.push_back(std::move(t));
  }
  return out;
}

std::set<std::string> BenchHistory::task_keys(std::int64_t run_id) const {
  Statement s(db_, "SELECT task_key FROM tasks WHERE run_id = ?");
  s.bind(1, run_id);
  std::set<std::string> keys;
  while (s.step()) keys.insert(s.text(0));
  return keys;
}

}  // namespace multigoal
