// The reports in a real browser: headless Chromium loads the paper report and the
// history dashboard as a user opens them (file://), and the DOM it built is checked:
// no console message, every figure an SVG with drawn content, the main tables there, and
// nothing loaded from outside the page (the reports are self-contained).
// Skipped where Chromium is absent, unless CI or MULTIGOAL_REQUIRE_CHROMIUM is set (as
// .ci/test.sh sets it): then it fails.

#include <cstdlib>
#include <filesystem>
#include <regex>
#include <sstream>

#include <gtest/gtest.h>

#include "test_support.hpp"

namespace {

using namespace multigoal;
using test_support::quote;
using test_support::read_text;

class Browser : public test_support::ScratchFixture<Browser> {
 public:
  static constexpr const char* kScratchName = "browser-test";

 protected:
  void SetUp() override {
    for (const char* name : {"chromium", "chromium-browser", "google-chrome"})
      if (std::system(("command -v " + std::string(name) + " >/dev/null 2>&1").c_str()) == 0) {
        browser_ = name;
        break;
      }
    if (browser_.empty()) {
      if (std::getenv("CI") || std::getenv("MULTIGOAL_REQUIRE_CHROMIUM"))
        FAIL() << "no Chromium to open the reports in (apt-get install chromium)";
      GTEST_SKIP() << "Chromium is not installed";
    }
  }
  std::string browser_;
};

struct PageCheck {
  int exit_code = 0;
  std::vector<std::string> console;  // every console message the page produced
  std::string dom;                   // the document after load (scripts run)
  int figures = 0;                   // <figure> elements
  int svgs = 0, drawn_svgs = 0;      // <svg> elements, and those with a path, line or shape inside
  std::vector<std::string> outside;  // src= or href= that leave the page
};

PageCheck open_in_browser(const std::string& browser, const std::string& page, const std::string& scratch) {
  static int n = 0;
  const std::string dom_file = scratch + "/dom" + std::to_string(n) + ".html",
                    log_file = scratch + "/console" + std::to_string(n) + ".txt",
                    profile = scratch + "/profile" + std::to_string(n);
  ++n;
  const std::string url = "file://" + std::filesystem::absolute(page).string();
  const std::string cmd = "timeout 120 " + browser + " --headless --no-sandbox --disable-gpu --no-first-run" +
                          " --user-data-dir=" + quote(profile) + " --enable-logging=stderr --v=0 --dump-dom " +
                          quote(url) + " >" + quote(dom_file) + " 2>" + quote(log_file);
  PageCheck c;
  const int status = std::system(cmd.c_str());
  c.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  c.dom = read_text(dom_file);
  std::istringstream log(read_text(log_file));
  for (std::string line; std::getline(log, line);)
    if (line.find(":CONSOLE") != std::string::npos) c.console.push_back(line);
  for (std::size_t p = c.dom.find("<figure"); p != std::string::npos; p = c.dom.find("<figure", p + 1)) ++c.figures;
  for (std::size_t p = c.dom.find("<svg"); p != std::string::npos; p = c.dom.find("<svg", p + 1)) {
    ++c.svgs;
    const std::size_t end = c.dom.find("</svg>", p);
    const std::string body = c.dom.substr(p, end == std::string::npos ? std::string::npos : end - p);
    static const std::regex shape("<(path|polyline|polygon|line|circle|rect)[ >]");
    // gnuplot's frame is a rect: a drawn figure has paths (curves, axes) as well.
    if (std::regex_search(body, shape) && body.find("<path") != std::string::npos) ++c.drawn_svgs;
  }
  static const std::regex link("(src|href)=\"([^\"#][^\"]*)\"");
  for (std::sregex_iterator it(c.dom.begin(), c.dom.end(), link), e; it != e; ++it) c.outside.push_back((*it)[0]);
  return c;
}

// The checks themselves can fail: a page with a script error and an empty SVG is caught.
TEST_F(Browser, ABrokenPageIsCaught) {
  const std::string page = write("broken.html",
                                 "<!DOCTYPE html><html><head><meta charset=\"utf-8\"><title>t</title></head><body>"
                                 "<figure><svg width=\"10\" height=\"10\"></svg></figure><img src=\"elsewhere.png\">"
                                 "<script>undefinedFunction();</script></body></html>");
  const PageCheck c = open_in_browser(browser_, page, path(""));
  ASSERT_EQ(c.exit_code, 0);
  ASSERT_EQ(c.console.size(), 1u);
  EXPECT_NE(c.console[0].find("undefinedFunction is not defined"), std::string::npos) << c.console[0];
  EXPECT_EQ(c.svgs, 1);
  EXPECT_EQ(c.drawn_svgs, 0);
  ASSERT_EQ(c.outside.size(), 1u);
  EXPECT_EQ(c.outside[0], "src=\"elsewhere.png\"");
}

TEST_F(Browser, PaperReportLoadsWithItsFiguresAndTables) {
  const std::string inst = std::string(MULTIGOAL_INSTANCES_DIR) + "/LIN-12A.json";
  ASSERT_EQ(run("solve " + quote(inst) + " --order reference:paper-multistart --out " + quote(path("a.json"))).code, 0);
  ASSERT_EQ(run("baseline " + quote(inst) + " --method nearest --out " + quote(path("b.json"))).code, 0);
  const auto rep = run("report " + quote(path("a.json")) + " " + quote(path("b.json")) + " --out " + quote(path("paper")));
  ASSERT_EQ(rep.code, 0) << rep.err;

  const PageCheck c = open_in_browser(browser_, path("paper") + "/index.html", path(""));
  ASSERT_EQ(c.exit_code, 0);
  EXPECT_TRUE(c.console.empty()) << c.console.front();
  EXPECT_GE(c.figures, 4);  // workspace, motion, two profiles
  EXPECT_EQ(c.svgs, c.figures);
  EXPECT_EQ(c.drawn_svgs, c.svgs);
  EXPECT_TRUE(c.outside.empty()) << c.outside.front();
  for (const char* id : {"id=\"summary\"", "id=\"instances\"", "id=\"paper\"", "id=\"profiles\""})
    EXPECT_NE(c.dom.find(id), std::string::npos) << id;
  EXPECT_NE(c.dom.find("<table"), std::string::npos);
  EXPECT_NE(c.dom.find("LIN-12A"), std::string::npos);
}

TEST_F(Browser, HistoryDashboardLoadsWithItsTrendsAndTables) {
  const std::string inst = std::string(MULTIGOAL_INSTANCES_DIR) + "/LIN-12A.json";
  const std::string suite = write("tiny.json", R"({"name": "tiny", "time_limit_s": 30, "instances": [{"file": ")" +
                                                   inst + R"("}], "methods": [
      {"name": "nearest", "command": ["baseline", "--method", "nearest"]},
      {"name": "min-turn", "command": ["baseline", "--method", "min-turn"]}]})");
  for (int k = 0; k < 3; ++k)
    ASSERT_EQ(run("bench --suite " + quote(suite) + " --db " + quote(path("h.db")) + " --time-repeats 1").code, 0);
  const auto rep = run("report --db " + quote(path("h.db")) + " --out " + quote(path("dash")));
  ASSERT_EQ(rep.code, 0) << rep.err;

  const PageCheck c = open_in_browser(browser_, path("dash") + "/index.html", path(""));
  ASSERT_EQ(c.exit_code, 0);
  EXPECT_TRUE(c.console.empty()) << c.console.front();
  EXPECT_EQ(c.figures, 3);  // the methods, and one per task
  EXPECT_EQ(c.svgs, c.figures);
  EXPECT_EQ(c.drawn_svgs, c.svgs);
  EXPECT_TRUE(c.outside.empty()) << c.outside.front();
  for (const char* id : {"id=\"history-trends\"", "id=\"history-runs\"", "id=\"history-tasks\""})
    EXPECT_NE(c.dom.find(id), std::string::npos) << id;
  EXPECT_NE(c.dom.find("<table class=\"results\">"), std::string::npos);
}

}  // namespace
