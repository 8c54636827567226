// io::Table, the reader of external datasets' text tables (src/io/table.hpp).
#include "io/table.hpp"

#include <gtest/gtest.h>

#include <string>

#include "testing/temp_dir.hpp"

namespace rovar::io {
namespace {

using rovar::testing::TempDir;
using rovar::testing::WriteFile;

TEST(Table, HeaderByNameQuotesAndTypedFields) {
  TempDir dir;
  const std::string path = dir.File("t.csv");
  WriteFile(path, "\xEF\xBB\xBFid, \"name\" ,value\n1,\"a, b\",2.5\n2, c ,x\n");
  Table table(path);
  table.ReadHeader();
  ASSERT_EQ(table.header().size(), 3u);
  EXPECT_EQ(table.header()[1], "name") << "BOM skipped, quotes and spaces removed";
  EXPECT_TRUE(table.Has("value"));
  EXPECT_FALSE(table.Has("missing"));
  EXPECT_EQ(table.Column("value"), 2);
  Row row;
  ASSERT_TRUE(table.Next(&row));
  EXPECT_EQ(row.line(), 2);
  ASSERT_EQ(row.size(), 3) << "a comma inside quotes does not split";
  EXPECT_EQ(row.Raw(1), "a, b");
  EXPECT_DOUBLE_EQ(row.Double(2), 2.5);
  EXPECT_EQ(row.Integer(0), 1);
  ASSERT_TRUE(table.Next(&row));
  EXPECT_EQ(row.Raw(1), "c");
  EXPECT_FALSE(row.TryDouble(2).has_value());
  EXPECT_FALSE(row.TryDouble(7).has_value());
  try {
    row.Double(2);
    ADD_FAILURE() << "no error for 'x'";
  } catch (const DataError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.line(), 3);
    EXPECT_EQ(e.column(), 3);
    EXPECT_EQ(e.field(), "value");
  }
  EXPECT_FALSE(table.Next(&row));
}

TEST(Table, MalformedTablesNameTheLine) {
  TempDir dir;
  WriteFile(dir.File("quote.csv"), "a,b\n1,\"open\n");
  Table quote(dir.File("quote.csv"));
  quote.ReadHeader();
  Row row;
  try {
    quote.Next(&row);
    ADD_FAILURE() << "no error for an unterminated quote";
  } catch (const DataError& e) {
    EXPECT_EQ(e.line(), 2);
    EXPECT_EQ(e.column(), 2);
  }
  WriteFile(dir.File("repeat.csv"), "a,b,a\n");
  Table repeat(dir.File("repeat.csv"));
  EXPECT_THROW(repeat.ReadHeader(), DataError);
  WriteFile(dir.File("empty.csv"), "");
  Table empty(dir.File("empty.csv"));
  EXPECT_THROW(empty.ReadHeader(), DataError);
  WriteFile(dir.File("ok.csv"), "a,b\n");
  Table ok(dir.File("ok.csv"));
  ok.ReadHeader();
  try {
    ok.Column("c");
    ADD_FAILURE() << "no error for a missing column";
  } catch (const DataError& e) {
    EXPECT_EQ(e.field(), "c");
    EXPECT_NE(std::string(e.what()).find("a, b"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Table(dir.File("nope.csv")), DataError);
}

TEST(Table, EmptyLinesAreRowsUnlessSkipped) {
  TempDir dir;
  WriteFile(dir.File("t.csv"), "a,b\n1,2\n\n3,4\n\n\n");
  Table strict(dir.File("t.csv"));
  strict.ReadHeader();
  Row row;
  ASSERT_TRUE(strict.Next(&row));
  ASSERT_TRUE(strict.Next(&row));
  EXPECT_EQ(row.line(), 3);
  EXPECT_THROW(row.CheckColumnCount(2), DataError) << "an empty line inside is a bad row";
  ASSERT_TRUE(strict.Next(&row));
  EXPECT_EQ(row.line(), 4);
  EXPECT_FALSE(strict.Next(&row)) << "trailing empty lines are not rows";

  TableOptions options;
  options.skip_empty_lines = true;
  Table lenient(dir.File("t.csv"), "t.csv", options);
  lenient.ReadHeader();
  int rows = 0;
  while (lenient.Next(&row)) {
    row.CheckColumnCount(2);
    ++rows;
  }
  EXPECT_EQ(rows, 2);
}

}  // namespace
}  // namespace rovar::io
