// Bad destinations and bad inputs, through the library and the command line: each is an
// exit 2 (or an InputError) that names it, before any work, and nothing is lost or
// replaced. The table of command-line cases is exit code 2 of the README's exit codes.

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "base/file_write.hpp"
#include "model/instance.hpp"
#include "solve/result.hpp"
#include "test_support.hpp"

namespace multigoal {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using test_support::quote;
using test_support::read_text;

const std::string kInstances = MULTIGOAL_INSTANCES_DIR;

struct BadInput : test_support::ScratchFixture<BadInput> {
  static constexpr const char* kScratchName = "bad-input";
};

TEST_F(BadInput, OutputChecksRefuseFoldersDevicesPipesAndMissingFolders) {
  fs::create_directories(path("folder"));
  ASSERT_EQ(::mkfifo(path("pipe").c_str(), 0600), 0);
  EXPECT_NO_THROW(check_output_file(path("new.json")));
  EXPECT_NO_THROW(check_output_file(write("old.json", "{}")));
  for (const std::string& bad : {path("folder"), path("pipe"), std::string("/dev/null"), path("none/x.json")}) {
    try {
      check_output_file(bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(bad.substr(0, bad.find("/x.json"))), std::string::npos) << e.what();
    }
  }
  EXPECT_NO_THROW(check_output_dir(path("folder")));
  EXPECT_NO_THROW(check_output_dir(path("to/be/made")));
  EXPECT_THROW(check_output_dir(path("old.json")), InputError);
  EXPECT_THROW(check_output_dir(path("old.json") + "/sub"), InputError);
  // Nothing was left behind by the probes.
  for (const auto& e : fs::directory_iterator(path("folder"))) ADD_FAILURE() << "left " << e.path();
}

TEST_F(BadInput, AtomicWriteNeverReplacesWhatIsNotARegularFile) {
  ASSERT_EQ(::mkfifo(path("fifo").c_str(), 0600), 0);
  EXPECT_THROW(write_file_atomically(path("fifo"), "text"), InputError);
  struct stat st{};
  ASSERT_EQ(::lstat(path("fifo").c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode)) << "the pipe was replaced";
  // A link is followed: its target is written, the link stays a link.
  write("target.json", "old");
  fs::create_symlink(path("target.json"), path("link.json"));
  write_file_atomically(path("link.json"), "new");
  EXPECT_TRUE(fs::is_symlink(path("link.json")));
  EXPECT_EQ(read_text(path("target.json")), "new");
}

TEST_F(BadInput, AWriteThatFailsAtTheEndKeepsTheTextInARescueFile) {
  fs::create_directories(path("taken"));
  const std::string text = "{\"finished\": true}\n";
  std::string message;
  try {
    write_file_or_rescue(path("taken"), text);
  } catch (const InputError& e) {
    message = e.what();
  }
  const std::string marker = "kept in '";
  const auto at = message.find(marker);
  ASSERT_NE(at, std::string::npos) << message;
  const std::string rescue = message.substr(at + marker.size(), message.find('\'', at + marker.size()) - at - marker.size());
  EXPECT_EQ(read_text(rescue), text);
  fs::remove(rescue);
  EXPECT_TRUE(fs::is_directory(path("taken")));
}

// One command line per bad input: exit 2, a message with the given words, and no output
// file where it must not be.
TEST_F(BadInput, CommandLineCasesExitTwoNamingTheProblem) {
  const std::string lin = quote(kInstances + "/LIN-12A.json");
  fs::create_directories(path("dir"));
  ASSERT_EQ(::mkfifo(path("cli-fifo").c_str(), 0600), 0);
  json typo = json::parse(read_text(kInstances + "/LIN-12A.json"));
  typo["elbw"] = "up";
  write("typo.json", typo.dump());
  json waypoint_typo = json::parse(read_text(kInstances + "/LIN-12A.json"));
  waypoint_typo["waypoints"][0]["label"] = "a";
  write("waypoint-typo.json", waypoint_typo.dump());
  write("bnb-options.json", json{{"time_limit_s", 5}}.dump());
  fs::create_directories(path("busy"));
  write("busy/keep.txt", "a file of the user's");
  struct Case {
    std::string args, words;
  };
  const std::vector<Case> cases = {
      {"heuristic " + lin + " --out " + quote(path("dir")), "is a folder"},
      {"solve " + lin + " --order reference:paper-multistart --out " + quote(path("cli-fifo")), "is a pipe"},
      {"solve " + lin + " --order reference:paper-multistart --out " + quote(path("no/such/x.json")),
       "does not exist"},
      {"summary " + quote(path("nothere.json")), "nothere.json"},
      {"report " + quote(path("nothere.json")) + " --out " + quote(path("report")), "nothere.json"},
      {"report --db " + quote(path("nothere.db")) + " --out " + quote(path("report")), "does not exist"},
      {"summary " + quote(path("dir")), "is a folder"},
      {"solve " + quote(path("typo.json")) + " --order 1,2", "did you mean \"elbow\""},
      {"solve " + quote(path("waypoint-typo.json")) + " --order 1,2", "waypoints[0].label"},
      {"heuristic " + lin + " --seed -1", "--seed"},
      {"heuristic " + lin + " --seed 18446744073709551616", "--seed"},
      {"heuristic " + lin + " --segments 99999999999", "--segments"},
      {"heuristic " + lin + " --time-limit 1e999", "--time-limit"},
      {"bench --suite smoke --db " + quote(path("dir")), "is a folder"},
      {"bnb " + lin + " --bound relaxation --branching most-fractional --certificate " + quote(path("c.json")),
       "--certificate needs --bound subset"},
      {"bnb " + lin + " --restriction-size 12", "--restriction-size 12: must be below"},
      {"bnb " + lin + " --restriction-levels 2", "--restriction-levels needs --restriction-size"},
      {"bnb " + lin + " --restriction-size 9 --restriction-levels 9", "--restriction-levels"},
      {"bnb " + lin + " --certificate " + quote(path("dir")), "is a folder"},
      {"bnb " + lin + " --subtree 12,99", "99 is not a waypoint"},
      {"bnb " + lin + " --subtree 12 --subtree 12,11", "one extends the other"},
      {"bnb " + lin + " --subtree 12,x", "'x' is not a waypoint id"},
      {"bnb " + lin + " --options " + quote(path("typo.json")), "unknown key"},
      {"bnb " + lin + " --options " + quote(path("bnb-options.json")) + " --time-limit 5", "drop --time-limit"},
      {"bnb " + lin + " --incumbent-file " + quote(path("typo.json")), "incumbent file"},
      {"bnb slurm " + lin + " --out " + quote(path("busy")) + " --time-limit 10", "is not an empty folder"},
      {"bnb slurm " + lin + " --out " + quote(path("new-tree")), "each part needs one"},
      {"bnb merge " + quote(path("busy")), "tree.json"},
      {"check-certificate " + quote(path("nothere.json")), "nothere.json"},
      {"check-certificate " + lin, "not a certificate"},
      {"check-certificate " + lin + " --segments 0", "--segments"},
  };
  for (const auto& c : cases) {
    const auto r = run(c.args);
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.words), std::string::npos) << c.args << "\n" << r.err;
  }
  EXPECT_FALSE(fs::exists(path("report")));
  EXPECT_FALSE(fs::exists(path("new-tree")));
  EXPECT_EQ(read_text(path("busy/keep.txt")), "a file of the user's");
  EXPECT_EQ(std::distance(fs::directory_iterator(path("busy")), fs::directory_iterator()), 1);
  struct stat st{};
  ASSERT_EQ(::lstat(path("cli-fifo").c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode));
}

TEST_F(BadInput, VersionAndResultsNameTheCommit) {
  const auto v = run("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_NE(v.out.find("commit "), std::string::npos) << v.out;
  EXPECT_EQ(v.out.find("commit unknown"), std::string::npos) << "built from a git checkout: " << v.out;
  const auto r = run("solve " + quote(kInstances + "/LIN-12A.json") + " --order reference:paper-multistart --out " +
                     quote(path("solved.json")) + " --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  const json j = json::parse(read_text(path("solved.json")));
  const std::string commit = j.at("provenance").at("commit").get<std::string>();
  EXPECT_NE(v.out.find(commit), std::string::npos) << commit << " vs " << v.out;
  EXPECT_EQ(j.at("instance_fingerprint"), instance_fingerprint(load_instance(kInstances + "/LIN-12A.json")));
}

TEST_F(BadInput, SummaryComparesTwoInstancesOfOneNameApart) {
  const auto a = run("solve " + quote(kInstances + "/LIN-12A.json") + " --order reference:paper-multistart --out " +
                     quote(path("six.json")) + " --quiet");
  ASSERT_EQ(a.code, 0) << a.err;
  json shorter = json::parse(read_text(kInstances + "/LIN-12A.json"));
  shorter["t_final"] = 5.0;
  write("LIN-12A-5s.json", shorter.dump());
  const auto b = run("solve " + quote(path("LIN-12A-5s.json")) + " --order reference:paper-multistart --out " +
                     quote(path("five.json")) + " --quiet");
  ASSERT_EQ(b.code, 0) << b.err;
  const auto s = run("summary " + quote(path("six.json")) + " " + quote(path("five.json")));
  EXPECT_EQ(s.code, 0) << s.err;
  EXPECT_NE(s.err.find("2 different instances"), std::string::npos) << s.err;
  // Each is the best known of its own instance: no gap between the two.
  auto count = [&s](const std::string& what) {
    int n = 0;
    for (auto at = s.out.find(what); at != std::string::npos; at = s.out.find(what, at + 1)) ++n;
    return n;
  };
  EXPECT_EQ(count("0.00%"), 2) << s.out;
  EXPECT_EQ(count("%"), 2) << s.out;
  EXPECT_NE(s.out.find("LIN-12A@"), std::string::npos) << s.out;
  // An instance edited inside a result no longer matches its fingerprint.
  json edited = json::parse(read_text(path("six.json")));
  edited["instance"]["t_final"] = 5.0;
  write("edited.json", edited.dump());
  EXPECT_THROW(load_result(path("edited.json")), InputError);
}

}  // namespace
}  // namespace multigoal
