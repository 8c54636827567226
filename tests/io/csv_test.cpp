// The internal CSV tokenizer and field parsers (src/io/csv.hpp).

#include "io/csv.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "io/io_test_util.hpp"

namespace rovar::io {
namespace {

using rovar::testing::Has;

int64_t Ns(const std::string& text, bool lenient = false) {
  int64_t t_ns = -1;
  std::string error;
  EXPECT_TRUE(ParseSecondsToNs(text, lenient, &t_ns, &error)) << text << ": " << error;
  return t_ns;
}

std::string NsError(const std::string& text, bool lenient = false) {
  int64_t t_ns = 0;
  std::string error;
  EXPECT_FALSE(ParseSecondsToNs(text, lenient, &t_ns, &error)) << text << " parsed as " << t_ns;
  return error;
}

TEST(Csv, SecondsParseExactly) {
  EXPECT_EQ(Ns("0"), 0);
  EXPECT_EQ(Ns("0.1"), 100'000'000);
  EXPECT_EQ(Ns("+2.5"), 2'500'000'000);
  EXPECT_EQ(Ns(".000000001"), 1);
  EXPECT_EQ(Ns("7."), 7'000'000'000);
  EXPECT_EQ(Ns("1403715529.112143517"), 1403715529112143517);
  EXPECT_EQ(Ns("0.066666667"), 66'666'667);
  EXPECT_EQ(Ns("9223372035.999999999"), 9223372035999999999);
  EXPECT_TRUE(Has(NsError("1.0000000000"), "more than 9 decimals"));
  EXPECT_TRUE(Has(NsError("-1"), "must be >= 0"));
  EXPECT_TRUE(Has(NsError("99999999999"), "out of range"));
  for (const char* bad : {"", ".", "1e9", "1.2.3", "0x10", "1 2", "nan", "+", "++1", "1,5"}) {
    EXPECT_TRUE(Has(NsError(bad), "expected a time")) << bad;
  }
}

TEST(Csv, LenientSecondsAcceptExponentAndRound) {
  EXPECT_EQ(Ns("1.403715529112143517e+09", true), 1403715529112143517);
  EXPECT_EQ(Ns("1.5E2", true), 150'000'000'000);
  EXPECT_EQ(Ns("25e-1", true), 2'500'000'000);
  EXPECT_EQ(Ns("0.0000000014", true), 1);
  EXPECT_EQ(Ns("0.0000000015", true), 2);
  EXPECT_EQ(Ns("0.9999999999", true), 1'000'000'000);
  EXPECT_EQ(Ns("1e-12", true), 0);
  EXPECT_TRUE(Has(NsError("1e", true), "expected a time"));
  EXPECT_TRUE(Has(NsError("1e+", true), "expected a time"));
  EXPECT_TRUE(Has(NsError("1e30", true), "out of range"));
  EXPECT_TRUE(Has(NsError("1e99999", true), "expected a time"));
}

TEST(Csv, FormatSecondsRoundTrips) {
  EXPECT_EQ(FormatSecondsNs(0), "0.000000000");
  EXPECT_EQ(FormatSecondsNs(66'666'667), "0.066666667");
  EXPECT_EQ(FormatSecondsNs(1403715529112143517), "1403715529.112143517");
  EXPECT_EQ(FormatSecondsNs(-1'500'000'000), "-1.500000000");
  EXPECT_EQ(FormatSecondsNs(std::numeric_limits<int64_t>::min()), "-9223372036.854775808");
  for (int64_t t : {int64_t{0}, int64_t{1}, int64_t{999'999'999}, int64_t{123'456'789'012}}) {
    EXPECT_EQ(Ns(FormatSecondsNs(t)), t);
  }
}

TEST(Csv, NumbersAndFormatting) {
  double v = 0.0;
  std::string error;
  EXPECT_TRUE(ParseFiniteDouble("-1.25e2", &v, &error));
  EXPECT_EQ(v, -125.0);
  EXPECT_TRUE(ParseFiniteDouble("+3", &v, &error));
  EXPECT_EQ(v, 3.0);
  for (const char* bad : {"", "nan", "inf", "-inf", "1e999", "1.0x", "+-1", "0x1p3", " 1"}) {
    EXPECT_FALSE(ParseFiniteDouble(bad, &v, &error)) << bad;
  }
  int64_t i = 0;
  EXPECT_TRUE(ParseInt64("-42", &i, &error));
  EXPECT_EQ(i, -42);
  for (const char* bad : {"", "1.0", "99999999999999999999", "+-1", "1e3"}) {
    EXPECT_FALSE(ParseInt64(bad, &i, &error)) << bad;
  }
  EXPECT_EQ(FormatFixed(-0.0000001, 6), "0.000000");
  EXPECT_EQ(FormatFixed(-1.5, 3), "-1.500");
}

TEST(Csv, Ids) {
  EXPECT_TRUE(IsValidId("agent_1"));
  EXPECT_TRUE(IsValidId("A-1.b:2"));
  for (const char* bad : {"", ".", "..", "a b", "a/b", "a,b", "\xc3\xa9", "a\"b"}) {
    EXPECT_FALSE(IsValidId(bad)) << bad;
  }
  EXPECT_FALSE(IsValidId(std::string(65, 'a')));
}

TEST(Csv, TokenizesRowsWithBomCrlfAndTrailingEmptyLines) {
  CsvFile csv("\xEF\xBB\xBFt, v\r\n1, 2.5 \r\n3,\r\n\r\n\n", "x.csv");
  EXPECT_EQ(csv.ExpectHeader({{"t", "v"}}), 0);
  CsvRow row;
  ASSERT_TRUE(csv.Next(&row));
  EXPECT_EQ(row.line(), 2);
  row.CheckColumnCount();
  EXPECT_EQ(row.TimeNs(0), 1'000'000'000);
  EXPECT_EQ(row.Double(1), 2.5);
  ASSERT_TRUE(csv.Next(&row));
  EXPECT_FALSE(row.OptionalDouble(1).has_value());
  try {
    row.Double(1);
    FAIL();
  } catch (const DataError& e) {
    EXPECT_EQ(std::string(e.what()), "x.csv:3:2 (v): empty field, expected a finite number");
    EXPECT_EQ(e.line(), 3);
    EXPECT_EQ(e.column(), 2);
    EXPECT_EQ(e.field(), "v");
  }
  EXPECT_FALSE(csv.Next(&row));
}

TEST(Csv, EmptyLineInTheMiddleIsARow) {
  CsvFile csv("a,b\n1,2\n\n3,4\n", "x.csv");
  csv.ExpectHeader({{"a", "b"}});
  CsvRow row;
  ASSERT_TRUE(csv.Next(&row));
  ASSERT_TRUE(csv.Next(&row));
  EXPECT_EQ(row.line(), 3);
  EXPECT_THROW(row.CheckColumnCount(), DataError);
  ASSERT_TRUE(csv.Next(&row));
  EXPECT_EQ(row.line(), 4);
  EXPECT_FALSE(csv.Next(&row));
}

TEST(Csv, HeaderMismatchExplainsTheDifference) {
  auto header_error = [](const std::string& text) {
    CsvFile csv(text, "f.csv");
    try {
      csv.ExpectHeader({{"t", "agent", "x", "y"}, {"t", "agent", "x", "y", "z"}});
    } catch (const DataError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_TRUE(Has(header_error("t,agent,x\n"), "f.csv:1: bad header 't,agent,x'"));
  EXPECT_TRUE(Has(header_error("t,agent,x\n"), "expected 't,agent,x,y' or 't,agent,x,y,z'"));
  EXPECT_TRUE(Has(header_error("t,agent,x\n"), "missing column(s) y"));
  EXPECT_TRUE(Has(header_error("t,agent,x,y,z,w\n"), "unexpected column(s) w"));
  EXPECT_TRUE(Has(header_error("t,agent,x,Y\n"), "column 'Y' should be 'y'"));
  EXPECT_TRUE(Has(header_error("agent,t,x,y\n"), "columns out of order"));
  EXPECT_TRUE(Has(header_error(""), "f.csv:1: empty file"));
  CsvFile with_z("t,agent,x,y,z\n", "f.csv");
  EXPECT_EQ(with_z.ExpectHeader({{"t", "agent", "x", "y"}, {"t", "agent", "x", "y", "z"}}), 1);
}

}  // namespace
}  // namespace rovar::io
