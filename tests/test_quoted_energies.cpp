// The energies the README and docs/ quote for a stated order, re-solved with today's code
// through the command line (tests/fixtures/quoted_energies.json says which and how): a
// figure in the docs that the code no longer gives fails here, so none goes stale.

#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "test_support.hpp"

using namespace multigoal::test_support;

namespace {

using namespace multigoal;
namespace fs = std::filesystem;

const fs::path kRoot = fs::path(MULTIGOAL_TESTS_DIR).parent_path();

const nlohmann::json& quotes() {
  static const nlohmann::json table = [] {
    std::ifstream in(kRoot / "tests/fixtures/quoted_energies.json");
    return nlohmann::json::parse(in);
  }();
  return table.at("quotes");
}

// Whether `text` holds `number` as a whole number: no digit (or decimal point and digit)
// right before or after it.
bool quotes_number(const std::string& text, const std::string& number) {
  for (std::size_t at = text.find(number); at != std::string::npos; at = text.find(number, at + 1)) {
    const bool digit_before = at > 0 && (std::isdigit(static_cast<unsigned char>(text[at - 1])) || text[at - 1] == '.');
    const std::size_t end = at + number.size();
    const bool digit_after = end < text.size() && (std::isdigit(static_cast<unsigned char>(text[end])) ||
                                                   (text[end] == '.' && end + 1 < text.size() &&
                                                    std::isdigit(static_cast<unsigned char>(text[end + 1]))));
    if (!digit_before && !digit_after) return true;
  }
  return false;
}

// Half a unit in the last printed digit of `number`.
double half_last_digit(const std::string& number) {
  const std::size_t point = number.find('.');
  const int decimals = point == std::string::npos ? 0 : static_cast<int>(number.size() - point - 1);
  return 0.5 * std::pow(10.0, -decimals);
}

class QuotedEnergy : public ::testing::TestWithParam<int> {};

TEST_P(QuotedEnergy, TheDocsFigureIsWhatTheCodeGives) {
  const nlohmann::json& q = quotes().at(GetParam());
  const std::string doc = q.at("doc"), quoted = q.at("quoted"), command = q.at("command");
  SCOPED_TRACE(doc + ": " + quoted + " from `" + command + "`");
  ASSERT_TRUE(quotes_number(read_text(kRoot / doc), quoted)) << doc << " no longer quotes " << quoted
                                                              << ": update tests/fixtures/quoted_energies.json";

  const fs::path scratch = make_scratch("quoted");
  std::string instance;
  if (q.at("instance").is_object()) {
    instance = (scratch / "instance.json").string();
    const CommandRun g = run_multigoal(scratch, "generate " + q["instance"].at("generate").get<std::string>() +
                                                    " --out " + quote(instance));
    ASSERT_EQ(g.code, 0) << g.err;
  } else {
    instance = (kRoot / q.at("instance").get<std::string>()).string();
  }
  const std::size_t space = command.find(' ');
  const std::string result = (scratch / "result.json").string();
  const CommandRun r = run_multigoal(scratch, command.substr(0, space) + " " + quote(instance) + " " +
                                                  command.substr(space + 1) + " --out " + quote(result));
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(result);
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_TRUE(j.at("energy").is_number()) << "no energy: status " << j.value("status", "?");
  const double energy = j["energy"].get<double>(), printed = std::stod(quoted);
  EXPECT_NEAR(energy, printed, std::max(half_last_digit(quoted), 2e-6 * std::abs(printed)))
      << "re-solved " << energy << " (status " << j.value("status", "?") << ")";
  std::error_code ec;
  fs::remove_all(scratch, ec);
}

INSTANTIATE_TEST_SUITE_P(Docs, QuotedEnergy, ::testing::Range(0, static_cast<int>(quotes().size())),
                         [](const ::testing::TestParamInfo<int>& info) {
                           std::string name = quotes().at(info.param).at("doc").get<std::string>() + "_" +
                                              std::to_string(info.param);
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name;
                         });

}  // namespace
