// The command-line positions (--from, --to, --start, --at; pose.hpp's parse_numbers):
// every field is one whole finite number. Issue 17: `vantage localize query --at` read
// "1,2abc" and "1,2," as (1, 2) through sscanf, and the five flags had five parsers.
#include <gtest/gtest.h>

#include "vantage/engine/error.hpp"
#include "vantage/storage/pose.hpp"

namespace vantage {
namespace {

std::string spec_error(const std::string& text) {
  try {
    parse_numbers(text, "--at", 2, 3, "X,Y[,HEADING]");
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    return e.what();
  }
  return "";
}

TEST(PositionSpec, EveryFieldIsOneWholeFiniteNumber) {
  EXPECT_EQ(parse_numbers("1,2", "--at", 2, 3, "X,Y"), (std::vector<double>{1, 2}));
  EXPECT_EQ(parse_numbers(" -1.5 , 2e3 ,90", "--at", 2, 3, "X,Y"), (std::vector<double>{-1.5, 2000, 90}));
  for (const char* bad : {"1,2abc", "1,2,", ",1,2", "1,,2", "1", "1,2,3,4", "", "nan,1", "1,inf", "1e999,0",
                          "0x10,1", "1;2", "1 2,3"}) {
    EXPECT_EQ(spec_error(bad), std::string("--at '") + bad + "': expected X,Y[,HEADING]") << bad;
  }
  // A long list stops at the first field past max_count.
  EXPECT_NE(spec_error(std::string(100000, '1') + std::string(",1", 1)).find("expected"), std::string::npos);
}

}  // namespace
}  // namespace vantage
