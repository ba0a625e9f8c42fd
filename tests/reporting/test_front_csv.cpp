// front.csv (writeFrontCsv, lib/atshift/reporting/shift_report.hpp) from given points, no solve:
// its exact text, one row per point with the compromise flagged once, written atomically.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "atshift/reporting/shift_report.hpp"
#include "support/temporary_directory.hpp"

namespace atshift {
namespace {

TEST(FrontCsv, HasOneRowPerPointAndFlagsTheCompromiseOnce) {
  const testing::TemporaryDirectory directory("front-csv");
  const std::string path = directory.file("front.csv");
  writeFrontCsv(path, {0.31, 0.4523456789012, 0.6}, {12.5, 3.25, 1e-7}, {"optimal", "acceptable", "optimal"}, 1);
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(),
            "point,duration_s,jerk_integral,status,compromise\n"
            "0,0.31,12.5,optimal,0\n"
            "1,0.4523456789,3.25,acceptable,1\n"  // ten significant digits
            "2,0.6,1e-07,optimal,0\n");
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(directory.path())) files += entry.is_regular_file();
  EXPECT_EQ(files, 1u) << "no temporary file left beside it";
}

}  // namespace
}  // namespace atshift
