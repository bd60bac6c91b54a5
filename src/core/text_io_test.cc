#include "omniguide/core/text_io.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>

namespace omniguide {
namespace {

TEST(TextIoTest, ParseDoubleIsStrict) {
  EXPECT_EQ(*ParseDouble(" 1.5 "), 1.5);
  EXPECT_EQ(*ParseDouble("+2e-3"), 2e-3);
  EXPECT_FALSE(ParseDouble("1.5m").has_value());
  EXPECT_FALSE(ParseDouble("").has_value());
  EXPECT_TRUE(std::isnan(*ParseDouble("nan")));
  EXPECT_FALSE(ParseFiniteDouble("nan").has_value());
  EXPECT_FALSE(ParseFiniteDouble("inf").has_value());
}

TEST(TextIoTest, CsvReportsLineNumbers) {
  std::istringstream good("# comment\nX,Y,Z\n1,2,3\n\n4, 5 ,6\n");
  CsvReadOptions options;
  options.columns = 3;
  const CsvTable table = *ReadNumericCsv(good, "stdin", options);
  EXPECT_EQ(table.header.size(), 3u);
  ASSERT_EQ(table.rows.size(), 2u);
  EXPECT_EQ(table.line_numbers[1], 5u);
  EXPECT_EQ(table.rows[1][1], 5.0);

  std::istringstream short_row("1,2,3\n1,2\n");
  const Expected<CsvTable> bad = ReadNumericCsv(short_row, "stdin", options);
  ASSERT_FALSE(bad.has_value());
  EXPECT_NE(bad.error().message.find("stdin:2"), std::string::npos) << bad.error().message;

  std::istringstream nan_row("1,2,3\n1,nan,3\n");
  const Expected<CsvTable> nan = ReadNumericCsv(nan_row, "stdin", options);
  ASSERT_FALSE(nan.has_value());
  EXPECT_NE(nan.error().message.find("stdin:2: column 2"), std::string::npos)
      << nan.error().message;

  std::istringstream word("1,2,3\n1,x,3\n");
  EXPECT_FALSE(ReadNumericCsv(word, "stdin", options).has_value());
}

TEST(TextIoTest, AtomicWriteReplacesAndLeavesNoTemporary) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / "omniguide_text_io_test";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::filesystem::path file = dir / "out.txt";
  ASSERT_TRUE(WriteFileAtomically(file, "first").ok());
  ASSERT_TRUE(WriteFileAtomically(file, "second").ok());
  EXPECT_EQ(*ReadFile(file), "second");
  int entries = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    entries += entry.is_regular_file();
  EXPECT_EQ(entries, 1);
  // An unwritable destination fails cleanly and names the path.
  const Status status = WriteFileAtomically(dir / "missing" / "x.txt", "data");
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.error().message.find("missing"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace omniguide
