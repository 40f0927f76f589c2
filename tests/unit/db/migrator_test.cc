#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "db/migrations.h"
#include "db/store.h"
#include "tests/support/temp_dir.h"

namespace kickoff::db {
namespace {

using ::testing::HasSubstr;

std::unique_ptr<Database> OpenOrDie(const std::string& path) {
  Result<std::unique_ptr<Database>> db = Database::Open(path);
  EXPECT_TRUE(db.ok()) << db.status().ToString();
  return std::move(db).value();
}

int Version(Database& db) {
  Result<int> v = SchemaVersion(db);
  EXPECT_TRUE(v.ok());
  return *v;
}

bool HasTable(Database& db, const std::string& name) {
  Result<Statement> st =
      db.Prepare("SELECT 1 FROM sqlite_schema WHERE type = 'table' AND name = ?");
  EXPECT_TRUE(st.ok());
  st->Bind(1, name);
  Result<bool> row = st->Step();
  return row.ok() && *row;
}

TEST(MigratorTest, EmbeddedMigrationsAreNumberedFromOne) {
  const auto& ms = EmbeddedMigrations();
  ASSERT_GE(ms.size(), 2u);
  for (size_t i = 0; i < ms.size(); ++i) {
    EXPECT_EQ(ms[i].version, static_cast<int>(i) + 1);
    EXPECT_EQ(std::string(ms[i].name).substr(0, 4),
              std::string(4 - std::to_string(i + 1).size(), '0') + std::to_string(i + 1));
  }
}

TEST(MigratorTest, FreshDatabaseGetsLatestSchemaInWalMode) {
  testing::TempDir dir;
  auto db = OpenOrDie(dir.File("k.db"));
  EXPECT_EQ(Version(*db), 0);
  ASSERT_TRUE(MigrateToLatest(*db).ok());
  EXPECT_EQ(Version(*db), static_cast<int>(EmbeddedMigrations().size()));
  for (const char* t :
       {"batches", "tasks", "match_results", "artifacts", "dataset_shards", "models"}) {
    EXPECT_TRUE(HasTable(*db, t)) << t;
  }
  Result<Statement> st = db->Prepare("PRAGMA journal_mode");
  ASSERT_TRUE(st.ok());
  ASSERT_TRUE(*st->Step());
  EXPECT_EQ(st->Text(0), "wal");
  // A commit is on stable storage when it returns (2: FULL), unless asked
  // otherwise (1: NORMAL).
  Result<Statement> sync = db->Prepare("PRAGMA synchronous");
  ASSERT_TRUE(sync.ok());
  ASSERT_TRUE(*sync->Step());
  EXPECT_EQ(sync->Int(0), 2);
  auto normal = Database::Open(dir.File("n.db"), Database::Sync::kNormal);
  ASSERT_TRUE(normal.ok());
  Result<Statement> n = (*normal)->Prepare("PRAGMA synchronous");
  ASSERT_TRUE(n.ok());
  ASSERT_TRUE(*n->Step());
  EXPECT_EQ(n->Int(0), 1);
  // Running again is a no-op.
  EXPECT_TRUE(MigrateToLatest(*db).ok());
}

TEST(MigratorTest, UpgradesFromEveryEarlierVersionKeepingData) {
  const auto& ms = EmbeddedMigrations();
  const int latest = static_cast<int>(ms.size());
  for (int from = 1; from < latest; ++from) {
    testing::TempDir dir;
    {
      auto db = OpenOrDie(dir.File("k.db"));
      ASSERT_TRUE(Migrate(*db, ms, from).ok());
      EXPECT_EQ(Version(*db), from);
      // Version 1 already has the queue: put a batch in it.
      ASSERT_TRUE(db->Exec("INSERT INTO batches (name, spec, teams, server, created_at) "
                           "VALUES ('old', '{}', '{}', '{}', 1)")
                      .ok());
    }
    Result<std::unique_ptr<Store>> store = Store::Open(dir.File("k.db"));
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    EXPECT_EQ(Version((*store)->database()), latest);
    Result<std::vector<BatchRow>> batches = (*store)->ListBatches(std::nullopt, 0);
    ASSERT_TRUE(batches.ok());
    ASSERT_EQ(batches->size(), 1u);
    EXPECT_EQ((*batches)[0].name, "old");
  }
}

TEST(MigratorTest, TheTasksRebuildKeepsRowsIdsReferencesAndForeignKeys) {
  testing::TempDir dir;
  {
    auto db = OpenOrDie(dir.File("k.db"));
    ASSERT_TRUE(Migrate(*db, EmbeddedMigrations(), 3).ok());
    ASSERT_TRUE(
        db->Exec("INSERT INTO batches (id, name, spec, teams, server, created_at) VALUES "
                 "(4, 'old', '{}', '{}', '{}', 1);"
                 "INSERT INTO tasks (id, batch_id, seq, kind, state, payload, max_attempts, "
                 "created_at, updated_at, finished_at) VALUES "
                 "(17, 4, 0, 'match', 'done', '{\"x\": 1}', 3, 1, 2, 2),"
                 "(18, 4, 1, 'match', 'queued', '{}', 3, 1, 1, NULL);"
                 "INSERT INTO match_results (task_id, batch_id, left_team, right_team, "
                 "outcome, validity, timings, provenance, exit_status, created_at) VALUES "
                 "(17, 4, 'A', 'B', 'completed', '{}', '{}', '{}', '{}', 2);")
            .ok());
  }
  Result<std::unique_ptr<Store>> store = Store::Open(dir.File("k.db"));
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  Result<TaskRow> t = (*store)->GetTask(17);
  ASSERT_TRUE(t.ok()) << t.status().ToString();
  EXPECT_EQ(t->payload, "{\"x\": 1}");
  EXPECT_EQ(t->state, TaskState::kDone);
  EXPECT_FALSE(t->in_test);
  EXPECT_EQ((*store)->ListMatchResults(4)->size(), 1u);
  EXPECT_EQ((*store)->GetTask(18)->state, TaskState::kQueued);
  Database& db = (*store)->database();
  Result<Statement> fk = db.Prepare("PRAGMA foreign_keys");
  ASSERT_TRUE(fk.ok());
  ASSERT_TRUE(*fk->Step());
  EXPECT_EQ(fk->Int(0), 1);  // back on after the rebuild
  // The references still hold: a result of a task that does not exist is refused.
  EXPECT_FALSE(db.Exec("INSERT INTO match_results (task_id, batch_id, left_team, right_team, "
                       "outcome, validity, timings, provenance, exit_status, created_at) VALUES "
                       "(99, 4, 'A', 'B', 'completed', '{}', '{}', '{}', '{}', 2)")
                   .ok());
  // And the new state is allowed, an unknown one is not.
  EXPECT_TRUE(db.Exec("UPDATE tasks SET state = 'not_needed' WHERE id = 18").ok());
  EXPECT_FALSE(db.Exec("UPDATE tasks SET state = 'skipped' WHERE id = 18").ok());
}

TEST(MigratorTest, ShardsAndModelsOfVersion4AreOfThePassSampling) {
  testing::TempDir dir;
  {
    auto db = OpenOrDie(dir.File("k.db"));
    ASSERT_TRUE(Migrate(*db, EmbeddedMigrations(), 4).ok());
    ASSERT_TRUE(
        db->Exec("INSERT INTO batches (id, name, spec, teams, server, created_at) VALUES "
                 "(2, 'old', '{}', '{}', '{}', 1);"
                 "INSERT INTO tasks (id, batch_id, seq, kind, state, payload, max_attempts, "
                 "created_at, updated_at) VALUES "
                 "(7, 2, 0, 'extract', 'done', '{}', 3, 1, 2),"
                 "(8, 2, 0, 'train', 'done', '{}', 3, 1, 2);"
                 "INSERT INTO dataset_shards (id, task_id, batch_id, team, level, samples, path, "
                 "created_at) VALUES (31, 7, 2, 'A', 'low', 12, 'artifacts/7/a.csv.gz', 3);"
                 "INSERT INTO models (task_id, batch_id, team, level, samples, metrics, path, "
                 "created_at) VALUES (8, 2, 'A', 'low', 12, '{}', 'artifacts/8/A.low.model', 4);")
            .ok());
  }
  Result<std::unique_ptr<Store>> store = Store::Open(dir.File("k.db"));
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  Result<std::vector<ShardRow>> shards = (*store)->ListShards(std::nullopt, std::nullopt);
  ASSERT_TRUE(shards.ok()) << shards.status().ToString();
  ASSERT_EQ(shards->size(), 1u);
  EXPECT_EQ((*shards)[0].samples, 12);
  EXPECT_EQ((*shards)[0].path, "artifacts/7/a.csv.gz");
  EXPECT_EQ((*shards)[0].sampling, Sampling::kPass);
  Result<std::vector<ModelRow>> models = (*store)->ListModels(std::nullopt);
  ASSERT_TRUE(models.ok()) << models.status().ToString();
  ASSERT_EQ(models->size(), 1u);
  EXPECT_EQ((*models)[0].sampling, Sampling::kPass);
  Database& db = (*store)->database();
  // One task may now hold a shard per sampling of a team and level, once each.
  const char* insert =
      "INSERT INTO dataset_shards (task_id, batch_id, team, level, samples, path, created_at, "
      "sampling) VALUES (7, 2, 'A', 'low', 90, 'artifacts/7/b.csv.gz', 3, ";
  EXPECT_TRUE(db.Exec(std::string(insert) + "'possession')").ok());
  EXPECT_FALSE(db.Exec(std::string(insert) + "'possession')").ok());
  EXPECT_FALSE(db.Exec(std::string(insert) + "'every')").ok());
  EXPECT_FALSE(db.Exec("UPDATE models SET sampling = 'every'").ok());
  // The references of the rebuilt table still hold.
  EXPECT_FALSE(db.Exec("INSERT INTO dataset_shards (task_id, batch_id, team, level, samples, "
                       "path, created_at) VALUES (99, 2, 'A', 'low', 1, 'x', 3)")
                   .ok());
}

TEST(MigratorTest, RefusesNewerDatabase) {
  testing::TempDir dir;
  {
    auto db = OpenOrDie(dir.File("k.db"));
    ASSERT_TRUE(MigrateToLatest(*db).ok());
    ASSERT_TRUE(db->Exec("PRAGMA user_version = 999").ok());
  }
  Result<std::unique_ptr<Store>> store = Store::Open(dir.File("k.db"));
  ASSERT_FALSE(store.ok());
  EXPECT_EQ(store.status().code(), StatusCode::kFailedPrecondition);
  EXPECT_THAT(store.status().message(), HasSubstr("database schema version 999 is newer"));
  EXPECT_THAT(store.status().message(), HasSubstr(dir.File("k.db")));
}

TEST(MigratorTest, FailedMigrationLeavesPreviousVersion) {
  testing::TempDir dir;
  auto db = OpenOrDie(dir.File("k.db"));
  std::vector<Migration> ms = {
      {1, "0001_one", "CREATE TABLE a (x INTEGER);"},
      {2, "0002_broken", "CREATE TABLE b (y INTEGER); INSERT INTO nowhere VALUES (1);"},
  };
  Status s = Migrate(*db, ms);
  ASSERT_FALSE(s.ok());
  EXPECT_THAT(s.message(), HasSubstr("migration 0002_broken"));
  EXPECT_EQ(Version(*db), 1);
  EXPECT_TRUE(HasTable(*db, "a"));
  EXPECT_FALSE(HasTable(*db, "b"));
}

TEST(MigratorTest, RejectsGapsInSequence) {
  auto db = OpenOrDie(":memory:");
  std::vector<Migration> ms = {{1, "0001_a", "SELECT 1;"}, {3, "0003_c", "SELECT 1;"}};
  EXPECT_THAT(Migrate(*db, ms).message(), HasSubstr("0003_c is out of sequence"));
}

TEST(MigratorTest, NotADatabaseIsRefused) {
  testing::TempDir dir;
  std::string path = dir.Write("junk.db", std::string(4096, 'x'));
  Result<std::unique_ptr<Store>> store = Store::Open(path);
  ASSERT_FALSE(store.ok());
  EXPECT_THAT(store.status().message(), HasSubstr("junk.db"));
}

}  // namespace
}  // namespace kickoff::db
