// The one progress writer of the commands (app/progress_line.h): escape codes only on a terminal.
#include <cstdio>
#include <string>

#include "progress_line.h"
#include "test_util.h"

namespace agglofit::testing {
namespace {

// What a ProgressLine wrote into a temporary file.
std::string Written(std::FILE* f) {
  std::string s;
  std::rewind(f);
  for (int c; (c = std::fgetc(f)) != EOF;) s += static_cast<char>(c);
  return s;
}

TEST(ProgressLine, OffATerminalItWritesPlainLinesAndAtMostOneStatusPerInterval) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  {
    app::ProgressLine p(f, false, 3600.0);
    for (int k = 0; k < 100; ++k) p.Status("step " + std::to_string(k));
    p.Line("stage done");
    p.Status("step 100");
    p.Clear();
  }
  // The first status, then only the kept line: the others fall inside the hour.
  EXPECT_EQ(Written(f), "step 0\nstage done\n");
  std::fclose(f);
}

TEST(ProgressLine, OnATerminalTheStatusIsRedrawnInPlaceAndErasedBeforeALine) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  {
    app::ProgressLine p(f, true);
    p.Status("step 1");
    p.Status("step 2");
    p.Line("stage done");
    p.Line("next");
    p.Status("step 3");
    p.Clear();
  }
  const std::string erase = "\r\033[K";
  EXPECT_EQ(Written(f), erase + "step 1" + erase + "step 2" + erase + "stage done\nnext\n" + erase + "step 3" + erase);
  std::fclose(f);
}

}  // namespace
}  // namespace agglofit::testing
