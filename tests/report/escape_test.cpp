#include "hdm/report/escape.h"

#include <gtest/gtest.h>

#include "report/xml_check.h"

namespace hdm::report {
namespace {

TEST(Escape, MarkupCharactersBecomeEntities) {
  EXPECT_EQ(escape(R"(a<b & "c" 'd'>)"), "a&lt;b &amp; &quot;c&quot; &#39;d&#39;&gt;");
  EXPECT_EQ(escape(""), "");
  EXPECT_EQ(escape("plain text"), "plain text");
}

TEST(Escape, KeepsValidUtf8AndWhitespace) {
  EXPECT_EQ(escape("torque (N·m)\tµ\n"), "torque (N·m)\tµ\n");
  EXPECT_EQ(escape("\xF0\x9F\x98\x80"), "\xF0\x9F\x98\x80");  // U+1F600, four bytes
}

TEST(Escape, ReplacesWhatXmlForbids) {
  const std::string replacement = "\xEF\xBF\xBD";
  EXPECT_EQ(escape(std::string("a\0b", 3)), "a" + replacement + "b");
  EXPECT_EQ(escape("\x01\x1F\x7F"), replacement + replacement + replacement);
  EXPECT_EQ(escape("caf\xE9"), "caf" + replacement);                           // Latin-1 byte, not UTF-8
  EXPECT_EQ(escape("\xC0\xAF"), replacement + replacement);                    // overlong '/'
  EXPECT_EQ(escape("\xED\xA0\x80"), replacement + replacement + replacement);  // surrogate
  EXPECT_EQ(escape("\xE2\x88"), replacement + replacement);                    // truncated sequence
  EXPECT_EQ(escape("\xEF\xBF\xBF"), replacement + replacement + replacement);  // U+FFFF
}

TEST(Escape, AnyBytesGiveWellFormedXml) {
  std::string bytes;
  for (int c = 0; c < 256; ++c) bytes += static_cast<char>(c);
  EXPECT_EQ(test::xml_problem("<r a=\"" + escape(bytes) + "\">" + escape(bytes) + "</r>"), "");
}

}  // namespace
}  // namespace hdm::report
